"""Level and ground a capture's floor: every sequence's feet on y = 0, with no tilt or drift.

Dance with Melody's floor is neither level nor steady (DATA.md): the lowest foot point's
10-second means move by 0.20 m (median over the 43 sequences), mostly because the capture
volume is tilted by a few degrees. A network trained on those heights learns to sink or
float. The build therefore, per sequence:

1. takes the lowest of the six foot points (ankles, heels, toes) of each frame;
2. keeps one contact sample per `stretch_seconds` stretch, the lowest of them (a foot
   stands on the floor at least once in any 2 s of dancing);
3. fits a plane y = a·x + b·z + c to those samples (least squares, refitted without the
   samples farther than `outlier_m` from the first fit) and turns the whole sequence
   about the samples' centroid so that plane is level;
4. removes the slow residual: the contact samples' heights after the turn, smoothed
   over `smooth_stretches` stretches and interpolated to every frame, are subtracted.

Measured in the build report (`floor` per sequence): tilt removed, the spread of the
contact heights and the range of the lowest foot's 10-second means, before and after.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .skeleton import JOINT_NAMES

FOOT_JOINTS: tuple[int, ...] = tuple(JOINT_NAMES.index(n) for n in (
    "right_ankle", "right_heel", "right_toe", "left_ankle", "left_heel", "left_toe"))
UP = np.array([0.0, 1.0, 0.0])


@dataclass(frozen=True)
class FloorConfig:
    level: bool = True  # False: the heights as captured (the builds before this option)
    stretch_seconds: float = 2.0
    outlier_m: float = 0.05
    smooth_stretches: int = 3  # Hann-weighted moving average over this many stretch samples


@dataclass
class FloorFix:
    """What leveling did to one sequence, for the report."""

    tilt_degrees: float
    before: dict[str, float]
    after: dict[str, float]

    def as_dict(self) -> dict:
        return {"tiltDegrees": round(self.tilt_degrees, 3), "before": self.before, "after": self.after}


def lowest_foot_points(positions_m: np.ndarray) -> np.ndarray:
    """(T, J, 3) → (T, 3): each frame's lowest foot point."""
    feet = positions_m[:, FOOT_JOINTS]  # (T, 6, 3)
    lowest = feet[..., 1].argmin(axis=1)
    return feet[np.arange(len(feet)), lowest]


def contact_samples(positions_m: np.ndarray, fps: float, stretch_seconds: float) -> tuple[np.ndarray, np.ndarray]:
    """(frame indices (S,), points (S, 3)): the lowest foot point of each stretch."""
    low = lowest_foot_points(positions_m)
    size = max(1, int(round(stretch_seconds * fps)))
    frames = []
    for start in range(0, len(low), size):
        chunk = low[start:start + size, 1]
        if len(chunk) >= size // 2 or start == 0:
            frames.append(start + int(chunk.argmin()))
    index = np.asarray(frames, dtype=np.int64)
    return index, low[index]


def fit_plane(points: np.ndarray, outlier_m: float) -> np.ndarray:
    """(a, b, c) of y = a·x + b·z + c: least squares, then again without outliers."""
    def solve(p: np.ndarray) -> np.ndarray:
        design = np.column_stack([p[:, 0], p[:, 2], np.ones(len(p))])
        return np.linalg.lstsq(design, p[:, 1], rcond=None)[0]

    if len(points) < 3:
        return np.array([0.0, 0.0, float(np.median(points[:, 1]))])
    coef = solve(points)
    residual = np.abs(points[:, 1] - (coef[0] * points[:, 0] + coef[1] * points[:, 2] + coef[2]))
    keep = residual <= outlier_m
    if keep.sum() >= max(3, len(points) // 2):
        coef = solve(points[keep])
    return coef


def rotation_to_up(normal: np.ndarray) -> np.ndarray:
    """3×3 rotation taking the unit vector `normal` onto +Y (Rodrigues)."""
    n = normal / np.linalg.norm(normal)
    axis = np.cross(n, UP)
    s, c = np.linalg.norm(axis), float(np.dot(n, UP))
    if s < 1e-12:
        return np.eye(3)
    k = axis / s
    cross = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + s * cross + (1.0 - c) * cross @ cross


def _smooth(values: np.ndarray, width: int) -> np.ndarray:
    if width <= 1 or len(values) < 2:
        return values.copy()
    kernel = np.hanning(width + 2)[1:-1]
    pad = width // 2
    padded = np.pad(values, pad, mode="edge")
    weights = np.convolve(np.ones_like(padded), kernel, mode="same")
    return (np.convolve(padded, kernel, mode="same") / weights)[pad:pad + len(values)]


def floor_stats(positions_m: np.ndarray, fps: float, stretch_seconds: float = 2.0) -> dict[str, float]:
    """Spread of contact heights (std, m), range of the lowest foot's 10 s means (m), and
    the share of frames whose lowest foot is within 3 cm of y = 0."""
    _, samples = contact_samples(positions_m, fps, stretch_seconds)
    low = lowest_foot_points(positions_m)[:, 1]
    block = int(round(10 * fps))
    means = [low[s:s + block].mean() for s in range(0, len(low) - block + 1, block)] or [low.mean()]
    return {"contactSpreadM": round(float(samples[:, 1].std()), 4),
            "tenSecondMeanRangeM": round(float(np.ptp(means)), 4),
            "within3cm": round(float((np.abs(low) <= 0.03).mean()), 4)}


def level_floor(positions_m: np.ndarray, fps: float, config: FloorConfig = FloorConfig()) -> tuple[np.ndarray, FloorFix]:
    """(T, J, 3) world metres → the same motion with its floor level at y = 0, and the fix."""
    before = floor_stats(positions_m, fps, config.stretch_seconds)
    _, samples = contact_samples(positions_m, fps, config.stretch_seconds)
    a, b, _ = fit_plane(samples, config.outlier_m)
    normal = np.array([-a, 1.0, -b])
    turn = rotation_to_up(normal)
    pivot = samples.mean(axis=0)
    out = (positions_m - pivot) @ turn.T + pivot
    # Each stretch's lowest point after the turn (re-picked: the turn can change which
    # frame is lowest), smoothed, interpolated to every frame, taken out.
    turned_frames, turned = contact_samples(out, fps, config.stretch_seconds)
    height = np.interp(np.arange(len(out)), turned_frames, _smooth(turned[:, 1], config.smooth_stretches))
    out[..., 1] -= height[:, None]
    tilt = float(np.degrees(np.arccos(np.clip(normal[1] / np.linalg.norm(normal), -1.0, 1.0))))
    return out.astype(positions_m.dtype), FloorFix(tilt, before, floor_stats(out, fps, config.stretch_seconds))
