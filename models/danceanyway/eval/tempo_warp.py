"""Tempo warp, the Python twin of web/generation/tempo-warp.ts (spec.json `tempoWarp`).

The networks run on the song as if it played at `referenceBpm`; the motion is read back
at the song's own frames. Each beat's rate r = clamp((bpm / referenceBpm)^exponent,
minRate, maxRate), bpm from the mean of the beat intervals within [0.7, 1.4]× their median
over `spanBeats` beats on each side; r is linear between beat frames and held outside
them; warped time τ[n] = Σ (r[t−1] + r[t]) / 2; features are read at the real instants of
the warped frames (`features`: the nearest row, or two rows interpolated), beats moved to
floor(τ[b] + ½), and every real frame n is read back from the warped dance at τ[n]
(`readBack`: Catmull-Rom through four warped frames, or linear between two). The same
arithmetic as the TS module (float64, features and positions stored as float32), so both
give the same dance within rounding.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


FEATURES = ("nearest", "linear")
READ_BACK = ("cubic", "linear")


@dataclass(frozen=True)
class TempoWarpSpec:
    reference_bpm: float = 87.5  # the train split's median tempo (MODEL_CARD.md "Tempo warp")
    exponent: float = 1.0
    min_rate: float = 0.7
    max_rate: float = 1.5
    span_beats: int = 3
    features: str = "nearest"  # "nearest" row or "linear" between two (the first version's)
    read_back: str = "cubic"  # "cubic" (Catmull-Rom through four warped frames) or "linear" between two

    def __post_init__(self) -> None:
        if self.features not in FEATURES:
            raise ValueError(f"tempoWarp.features must be one of {', '.join(FEATURES)}, got {self.features!r}")
        if self.read_back not in READ_BACK:
            raise ValueError(f"tempoWarp.readBack must be one of {', '.join(READ_BACK)}, got {self.read_back!r}")

    @staticmethod
    def from_spec(spec: dict) -> "TempoWarpSpec | None":
        w = spec.get("tempoWarp")
        if w is None:
            return None
        # Sets exported before the two switches read two feature rows and the motion back linearly.
        return TempoWarpSpec(float(w["referenceBpm"]), float(w["exponent"]), float(w["minRate"]),
                             float(w["maxRate"]), int(w["spanBeats"]), str(w.get("features", "linear")),
                             str(w.get("readBack", "linear")))

    def to_spec(self) -> dict:
        return {"referenceBpm": self.reference_bpm, "exponent": self.exponent, "minRate": self.min_rate,
                "maxRate": self.max_rate, "spanBeats": self.span_beats, "features": self.features,
                "readBack": self.read_back}


@dataclass(frozen=True)
class TempoWarp:
    real_frames: int
    warped_frames: int
    tau: np.ndarray  # (real_frames,) float64
    beat_rates: np.ndarray  # (beats,) float64
    identity: bool
    features: str = "linear"
    read_back: str = "linear"


def _local_period(d: list[int]) -> float:
    s = sorted(d)
    m = len(s)
    median = s[(m - 1) // 2] if m % 2 == 1 else 0.5 * (s[m // 2 - 1] + s[m // 2])
    kept = [x for x in d if 0.7 * median <= x <= 1.4 * median]
    return sum(kept) / len(kept)


def beat_rates(beat_frames: np.ndarray, fps: float, w: TempoWarpSpec) -> np.ndarray:
    b = [int(x) for x in beat_frames]
    n = len(b)
    rates = np.ones(n, dtype=np.float64)
    if n < 2 or w.exponent == 0:
        return rates
    for i in range(n):
        lo, hi = max(0, i - w.span_beats), min(n - 1, i + w.span_beats)
        bpm = 60.0 * fps / _local_period([b[j + 1] - b[j] for j in range(lo, hi)])
        rates[i] = min(w.max_rate, max(w.min_rate, math.pow(bpm / w.reference_bpm, w.exponent)))
    return rates


def build(beat_frames: np.ndarray, real_frames: int, fps: float, w: TempoWarpSpec) -> TempoWarp:
    """beat_frames: sorted, distinct ints in [0, real_frames)."""
    if real_frames < 1:
        raise ValueError(f"tempo warp: real_frames must be ≥ 1, got {real_frames}")
    b = np.asarray(beat_frames, dtype=np.int64)
    rates = beat_rates(b, fps, w)
    n = len(b)
    r = np.ones(real_frames, dtype=np.float64)
    if n > 0:
        for t in range(real_frames):
            i = int(np.searchsorted(b, t, side="right"))  # b[i-1] <= t < b[i]
            if i == 0:
                r[t] = rates[0]
            elif i == n:
                r[t] = rates[n - 1]
            else:
                f = (t - b[i - 1]) / (b[i] - b[i - 1])
                r[t] = rates[i - 1] + f * (rates[i] - rates[i - 1])
    tau = np.zeros(real_frames, dtype=np.float64)
    for t in range(1, real_frames):  # sequential, as the TS loop (same rounding)
        tau[t] = tau[t - 1] + 0.5 * (r[t - 1] + r[t])
    warped = int(math.ceil(tau[-1] - 1e-9)) + 1
    return TempoWarp(real_frames, warped, tau, rates, bool(np.all(r == 1.0)), w.features, w.read_back)


def warp_beat_frames(beat_frames: np.ndarray, warp: TempoWarp) -> np.ndarray:
    out: list[int] = []
    for bf in beat_frames:
        f = int(math.floor(warp.tau[int(bf)] + 0.5))
        if f < warp.warped_frames and (not out or f != out[-1]):
            out.append(f)
    return np.asarray(out, dtype=np.int64)


def warp_rows(rows: np.ndarray, warp: TempoWarp) -> np.ndarray:
    """(real_frames, ...) float32 rows read at the real instants of the warped frames: the
    nearest row (the later one at a tie) or the two around the instant interpolated."""
    if rows.shape[0] != warp.real_frames:
        raise ValueError(f"tempo warp: {rows.shape[0]} rows, expected {warp.real_frames}")
    tau, T = warp.tau, warp.real_frames
    j = np.arange(warp.warped_frames, dtype=np.float64)
    n = np.clip(np.searchsorted(tau, j, side="right") - 1, 0, T - 1)  # tau[n] <= j < tau[n+1]
    nxt = np.minimum(n + 1, T - 1)
    f = np.where(n + 1 < T, (j - tau[n]) / np.where(n + 1 < T, tau[nxt] - tau[n], 1.0), 0.0)
    if warp.features == "nearest":
        return rows[np.where(f >= 0.5, nxt, n)].astype(np.float32)
    f = f.reshape((-1,) + (1,) * (rows.ndim - 1))
    x = rows.astype(np.float64)
    return ((1 - f) * x[n] + f * x[nxt]).astype(np.float32)


def read_back_taps(warp: TempoWarp) -> tuple[np.ndarray, np.ndarray]:
    """The warped frames each real frame is read from, (real_frames, taps) int64, and their
    weights (real_frames, taps) float64, at τ[n] = j0 + f: linear j0, j0 + 1 with 1 − f, f;
    cubic j0 − 1 … j0 + 2 with the Catmull-Rom weights; indices clamped to the grid."""
    last = warp.warped_frames - 1
    j0 = np.minimum(np.floor(warp.tau).astype(np.int64), last)
    f = warp.tau - j0
    if warp.read_back == "linear":
        return np.stack([j0, np.minimum(j0 + 1, last)], 1), np.stack([1 - f, f], 1)
    f2, f3 = f * f, f * f * f
    idx = np.stack([np.maximum(j0 - 1, 0), j0, np.minimum(j0 + 1, last), np.minimum(j0 + 2, last)], 1)
    w = np.stack([0.5 * (-f + 2 * f2 - f3), 0.5 * (2 - 5 * f2 + 3 * f3), 0.5 * (f + 4 * f2 - 3 * f3),
                  0.5 * (f3 - f2)], 1)
    return idx, w


def _read_back(x: np.ndarray, idx: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Σ_k w[:, k] x[idx[:, k]] in float64, summed in the taps' order (as the TS loop)."""
    shape = (-1,) + (1,) * (x.ndim - 1)
    out = w[:, 0].reshape(shape) * x[idx[:, 0]]
    for k in range(1, idx.shape[1]):
        out = out + w[:, k].reshape(shape) * x[idx[:, k]]
    return out


def unwarp_rows(warped: np.ndarray, warp: TempoWarp) -> np.ndarray:
    """(warped_frames, ...) rows → (real_frames, ...): real frame n read back at τ[n]."""
    idx, w = read_back_taps(warp)
    return _read_back(warped.astype(np.float64), idx, w).astype(np.float32)


def _tree_order(parents: list[int]) -> list[int]:
    order = [parents.index(-1)]
    i = 0
    while i < len(order):
        order.extend(j for j in range(len(parents)) if parents[j] == order[i])
        i += 1
    return order


def unwarp_frames(warped: np.ndarray, warp: TempoWarp, parents: list[int], bone_children: list[int],
                  bone_lengths_m, feet: list[int]) -> np.ndarray:
    """(warped_frames, J, 3) positions → (real_frames, J, 3), as tempo-warp.ts unwarpFrames:
    at τ[n] the root read back, each bone's vector read back and scaled to its length, the
    frame moved so its lowest foot point is where the linear interpolation of the two warped
    frames' lowest foot points around τ[n] is."""
    last = warp.warped_frames - 1
    j0 = np.minimum(np.floor(warp.tau).astype(np.int64), last)
    f = (warp.tau - j0)[:, None]
    j1 = np.minimum(j0 + 1, last)
    w = warped.astype(np.float64)
    A, B = w[j0], w[j1]
    idx, weights = read_back_taps(warp)
    order = _tree_order(list(parents))
    bone_of = {c: b for b, c in enumerate(bone_children)}
    out = np.zeros((warp.real_frames, w.shape[1], 3), dtype=np.float64)
    root = order[0]
    out[:, root] = _read_back(w[:, root], idx, weights)
    for c in order[1:]:
        p = parents[c]
        va = A[:, c] - A[:, p]
        v = _read_back(w[:, c] - w[:, p], idx, weights)
        length = np.sqrt((v ** 2).sum(-1))
        bad = ~(length > 1e-9)
        v = np.where(bad[:, None], va, v)
        length = np.where(bad, np.maximum(np.sqrt((va ** 2).sum(-1)), 1e-9), length)
        out[:, c] = out[:, p] + v * (float(bone_lengths_m[bone_of[c]]) / length)[:, None]
    lowest = lambda x: x[:, feet, 1].min(axis=1)  # noqa: E731
    shift = (1 - f[:, 0]) * lowest(A) + f[:, 0] * lowest(B) - lowest(out)
    out[:, :, 1] += shift[:, None]
    return out.astype(np.float32)
