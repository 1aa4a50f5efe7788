"""Feet and floor of a motion: how close the lowest foot stays to the floor, whether it
drifts, and how much the feet slide while they are on the floor (issue 16, item 4).

The same measures as web/motion/floor-metrics.ts (the engine's test reads that one):
- lowest foot: per frame, the lowest of the four foot points (heels and toes) above the
  floor, metres; generated motion stands on y = 0 (the engine grounds it there);
- near floor: share of frames whose lowest foot is within `near_m` (3 cm) of the floor;
- drift: the mean lowest-foot height of every whole `block_s` (10 s) stretch; the worst
  |mean| says whether the dance sinks or rises over the song;
- sliding: mean horizontal speed (m/s) of foot points that are within `contact_m` (3 cm)
  of the floor on both frames of a step (feet on the floor, gliding or standing);
  contact sliding: the same over those also slower than 0.3 m/s (the creep of planted
  feet, the contacts of web/character/foot-lock.ts).

The capture floor of the data is neither flat nor fixed (issue 16: tilted, drifting), so
for real motion pass `floor_y = rolling_floor(...)`: a low percentile of the lowest foot
over a short running window, per frame.

Hook into the evaluation (eval/run.py): for each generated dance `floor_report(dance.positions)`,
for each ground-truth sequence `floor_report(pos, floor_y=rolling_floor(lowest_foot(pos)))`,
and write both next to the other metrics.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..data.skeleton import JOINT_NAMES
from .foot_shape import angle_deg

MOTION_FPS = 10.0
FOOT_POINTS = ("left_heel", "left_toe", "right_heel", "right_toe")
UP = 1


@dataclass(frozen=True)
class FloorConfig:
    fps: float = MOTION_FPS
    near_m: float = 0.03
    block_s: float = 10.0
    contact_m: float = 0.03
    contact_speed_mps: float = 0.3


@dataclass(frozen=True)
class FloorReport:
    frames: int
    near_floor_share: float  # frames with |lowest foot| ≤ near_m
    block_means_m: list[float]  # mean lowest-foot height per whole block_s stretch
    worst_block_mean_m: float  # the block mean farthest from 0 (signed)
    lowest_min_m: float
    lowest_max_m: float
    sliding_mps: float  # mean horizontal speed of foot points low on both frames of a step
    contact_sliding_mps: float  # the same over those also slower than contact_speed_mps (planted feet's creep)
    contact_share: float  # share of (foot point, step) pairs in contact

    def as_dict(self) -> dict:
        return asdict(self)


def _foot_indices() -> list[int]:
    return [JOINT_NAMES.index(name) for name in FOOT_POINTS]


def lowest_foot(positions: np.ndarray) -> np.ndarray:
    """(T, 23, 3) → (T,) height of the lowest foot point (world y, metres)."""
    return positions[:, _foot_indices(), UP].min(axis=1)


JOIN_EASE_FRAMES = 5


def ground_shifts(lowest: np.ndarray, ease_join: bool) -> np.ndarray:
    """web/motion/grounding.ts `groundFrames`: the vertical shift of each of a window's new
    frames (lowest foot heights `lowest`) that puts its lowest foot point on y = 0; with
    `ease_join` the first frame's shift is eased in over JOIN_EASE_FRAMES frames."""
    shifts = -np.asarray(lowest, dtype=np.float64)
    if ease_join:
        i = np.arange(min(len(shifts), JOIN_EASE_FRAMES))
        shifts[i] -= shifts[0] * (1 - (i + 1) / (JOIN_EASE_FRAMES + 1))
    return shifts


CONTACT_FULL_M = 0.015
CONTACT_FULL_MPS = 0.15


def contact_weight(height_m: np.ndarray, speed_mps: np.ndarray) -> np.ndarray:
    """How much a foot point carries the body over a step, in [0, 1] (web/motion/grounding.ts)."""
    low = np.clip((2 * CONTACT_FULL_M - height_m) / CONTACT_FULL_M, 0.0, 1.0)
    slow = np.clip((2 * CONTACT_FULL_MPS - speed_mps) / CONTACT_FULL_MPS, 0.0, 1.0)
    return low * slow


def stance_corrections(positions: np.ndarray, root_step_xz: np.ndarray, root_joint: int,
                       fps: float = MOTION_FPS) -> np.ndarray:
    """The engine's hold on feet in contact (web/motion/grounding.ts `holdStance`).

    positions (F + 1, J, 3): grounded frames f0 − 1 … f0 + F − 1 (only their heights and
    root-relative offsets are read); root_step_xz (F, 2): the network's root step into each
    of the F frames. Returns (F, 2): the correction of each step's horizontal root motion,
    c = −Σ w_p d_p / max(Σ w_p, ½) over the foot points' steps d_p and contact weights w_p.
    """
    pos = positions.astype(np.float64)
    feet = _foot_indices()
    rel = pos[:, feet][..., [0, 2]] - pos[:, root_joint, None][..., [0, 2]]  # (F + 1, 4, 2)
    step = np.asarray(root_step_xz, dtype=np.float64)[:, None, :] + rel[1:] - rel[:-1]
    height = np.maximum(pos[:-1, feet, UP], pos[1:, feet, UP])
    weight = contact_weight(height, np.linalg.norm(step, axis=-1) * fps)  # (F, 4)
    return -(weight[..., None] * step).sum(axis=1) / np.maximum(weight.sum(axis=1), 0.5)[:, None]


def rolling_floor(lowest: np.ndarray, fps: float = MOTION_FPS, window_s: float = 2.0,
                  percentile: float = 10.0) -> np.ndarray:
    """Per-frame floor of a motion whose floor moves: the `percentile` of the lowest foot
    over the `window_s` centred on each frame (the real data's floor, for its numbers)."""
    half = max(1, int(round(window_s * fps / 2)))
    out = np.empty(len(lowest))
    for t in range(len(lowest)):
        out[t] = np.percentile(lowest[max(0, t - half): t + half + 1], percentile)
    return out


def floor_report(positions: np.ndarray, floor_y: float | np.ndarray = 0.0,
                 cfg: FloorConfig = FloorConfig()) -> FloorReport:
    """Feet-and-floor measures of one motion (T, 23, 3), world metres, Y up."""
    if positions.ndim != 3 or positions.shape[0] < 2 or positions.shape[2] != 3:
        raise ValueError(f"floor_report needs (T >= 2, joints, 3) positions, got {positions.shape}")
    pos = positions.astype(np.float64)
    frames = pos.shape[0]
    floor = np.broadcast_to(np.asarray(floor_y, dtype=np.float64), (frames,))
    lowest = lowest_foot(pos) - floor
    block = int(round(cfg.block_s * cfg.fps))
    means = [float(lowest[b: b + block].mean()) for b in range(0, frames - block + 1, block)]
    if not means:  # shorter than one block: the whole motion is the block
        means = [float(lowest.mean())]
    worst = max(means, key=abs)
    feet = pos[:, _foot_indices()]  # (T, 4, 3)
    height = feet[..., UP] - floor[:, None]
    contact = (height[1:] < cfg.contact_m) & (height[:-1] < cfg.contact_m)  # (T − 1, 4)
    step = np.linalg.norm(np.diff(feet[..., [0, 2]], axis=0), axis=-1) * cfg.fps
    sliding = float(step[contact].mean()) if contact.any() else float("nan")
    planted = contact & (step < cfg.contact_speed_mps)
    creep = float(step[planted].mean()) if planted.any() else float("nan")
    return FloorReport(frames=frames, near_floor_share=float(np.mean(np.abs(lowest) <= cfg.near_m)),
                       block_means_m=means, worst_block_mean_m=float(worst),
                       lowest_min_m=float(lowest.min()), lowest_max_m=float(lowest.max()),
                       sliding_mps=sliding, contact_sliding_mps=creep, contact_share=float(contact.mean()))


def foot_shape_measures(positions: np.ndarray, foot_angle_deg: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    """Per frame and foot (T·2,): whether the angle between ankle→heel and heel→toe is
    inside `foot_angle_deg` (the capture's, eval/foot_shape.py), and how high the ankle is
    above its own foot's lowest point (metres): a foot folded into a stick stands tall."""
    inside, above = [], []
    for side in ("left", "right"):
        a, h, t = (positions[:, JOINT_NAMES.index(f"{side}_{n}")] for n in ("ankle", "heel", "toe"))
        angle = angle_deg(h - a, t - h)
        inside.append((angle >= foot_angle_deg[0] - 0.01) & (angle <= foot_angle_deg[1] + 0.01))
        above.append(a[:, UP] - np.minimum(h[:, UP], t[:, UP]))
    return np.concatenate(inside), np.concatenate(above)


def floor_summary(truth: list[np.ndarray], dances: dict[str, list[np.ndarray]],
                  cfg: FloorConfig = FloorConfig(), foot_angle_deg: tuple[float, float] | None = None) -> dict:
    """Issue 16 item 4 over a split: per variant (and the ground truth, whose floor the
    dataset build levelled to y = 0) the share of frames near the floor, the worst 10 s
    mean and the sliding of feet on the floor, frames of all songs pooled; with
    `foot_angle_deg` (the train split's foot range) also the share of feet in that shape
    and the median height of an ankle above its own foot."""
    def pooled(motions: list[np.ndarray]) -> dict:
        out = floor_measures(motions)
        if foot_angle_deg is not None:
            inside, above = zip(*(foot_shape_measures(m, foot_angle_deg) for m in motions))
            out["footShapeShare"] = float(np.concatenate(inside).mean())
            out["ankleAboveFootMedianM"] = float(np.median(np.concatenate(above)))
        return out

    def floor_measures(motions: list[np.ndarray]) -> dict:
        reports = [floor_report(m, cfg=cfg) for m in motions]
        frames = np.array([r.frames for r in reports], dtype=np.float64)
        contact = np.array([r.contact_share * (r.frames - 1) for r in reports])

        def weighted(values: list[float], weights: np.ndarray) -> float:
            v = np.asarray(values, dtype=np.float64)
            ok = np.isfinite(v) & (weights > 0)
            return float(np.sum(v[ok] * weights[ok]) / np.sum(weights[ok])) if ok.any() else float("nan")

        return {"nearFloorShare": weighted([r.near_floor_share for r in reports], frames),
                "worstBlockMeanM": float(max((r.worst_block_mean_m for r in reports), key=abs)),
                "slidingMps": weighted([r.sliding_mps for r in reports], contact),
                "contactSlidingMps": weighted([r.contact_sliding_mps for r in reports], contact)}

    return {"goal": {"nearFloorShare": f"≥ 90 % within {cfg.near_m * 100:.0f} cm",
                     "worstBlockMeanM": f"|10 s mean| ≤ {cfg.near_m * 100:.0f} cm",
                     "contactSlidingMps": "≤ the ground truth's"},
            "groundTruth": pooled(truth), "models": {v: pooled(d) for v, d in dances.items()}}
