"""Motion features for FID and diversity: kinetic (AIST++ API / Bailando) and geometric.

Both take joint positions (T, J, 3) in metres, Y up, on our 10 fps grid. As Bailando's
`calc_and_save_feats` does, positions are the world positions with the frame-0 root
subtracted (kinetic features ignore the offset; the geometric ones use only
differences, so the choice only matters for reading the arrays).

Kinetic features (AIST++ `extract_kinetic_features`): per joint, in joint order,
[mean horizontal kinetic energy, mean vertical kinetic energy, mean energy expenditure],
69-d for our 23 joints (72-d for SMPL's 24). The velocity at frame i (i = 1 … T−1) is
the mean of the frame differences p[k] − p[k−1] for k in [i−2, i+2] ∩ [1, T−1]
(sliding window 2), divided by the frame time; "horizontal" is the norm of the two
non-up components, "vertical" the up component; the acceleration is the mean of the
second differences p[k+1] − 2p[k] + p[k−1] for k in [i−2, i+2] ∩ [1, T−2] over the
frame time squared; each of the three is averaged over i = 1 … T−1 (divided by T − 1).
Frame time: the reference passes the true frame time of its 60 fps data (1/60 s), so
the features are physical (m²/s², m/s²); we pass 1/fps = 0.1 s for our 10 fps motion,
generated and real alike (the dataset resamples the 25 fps capture to 10 fps with a
low-pass, so both sets are compared at the same rate). Up axis: Y, as the reference's
`up_vec="y"`.

Geometric features (AIST++ `ManualFeatures`, the 32 boolean relations of Müller et
al.), each averaged over frames 1 … T−1, in the reference's order. Its SMPL joints map
to ours as follows (neck, belly and chest are virtual points on our spine line, because
our skeleton has one spine point, the waist, and two shoulders; the heights follow
SMPL's rest pose, where spine1 sits at ~0.2 and spine3 at ~0.6 of the pelvis→neck
distance):

| SMPL (reference) | ours |
|---|---|
| root (pelvis) | spine (2) |
| lhip / rhip | left_hip (16) / right_hip (7) |
| lknee / rknee | left_knee (17) / right_knee (8) |
| lankle / rankle | left_ankle (18) / right_ankle (9) |
| ltoes / rtoes | left_toe (20) / right_toe (11) |
| neck | midpoint of left_shoulder (12) and right_shoulder (3) |
| belly (spine1) | spine + 0.2 · (neck − spine) |
| chest (spine3) | spine + 0.6 · (neck − spine) |
| lshoulder / rshoulder | left_shoulder (12) / right_shoulder (3) |
| lelbow / relbow | left_elbow (13) / right_elbow (4) |
| lwrist / rwrist | left_wrist (14) / right_wrist (5) |
| y_min | (0, lowest joint height of the frame, 0), over our 23 joints |
| (head, collars, hands) | not used by the 32 relations |

Thresholds are multiples of the humerus length `hl`, shoulder width `sw` and hip width
`hw`. The reference fixes them from SMPL's rest pose; we measure them on our skeleton
(`BodyScale.from_positions`: mean shoulder→elbow length and mean shoulder and hip
widths over the reference set), so a threshold keeps its meaning relative to the body.
Two reference details kept on purpose, so that the relations mean what they mean in
published numbers: velocity relations divide frame differences by a hard-coded
1/120 s although AIST++ runs at 60 fps, i.e. they act on twice the physical speed
(`GeometricConfig.reference_speed_factor` = 2: we compute physical speed at our fps
and double it); and `f_move(j1, j2, j3, j4)` measures the velocity of j3 (not j4)
relative to j1 along j1→j2.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..data.skeleton import JOINT_NAMES, ROOT_JOINT, forward_kinematics

MOTION_FPS = 10.0
UP_AXIS = 1  # Y up (ARCHITECTURE.md "Units and conventions")


def joint_index(name: str) -> int:
    try:
        return JOINT_NAMES.index(name)
    except ValueError:
        raise ValueError(f"unknown joint {name!r}; joints are {', '.join(JOINT_NAMES)}") from None


def world_positions(poses: np.ndarray, root: np.ndarray, bone_lengths_m: np.ndarray) -> np.ndarray:
    """Unit bones (T, 22, 3) + root path (T, 3) → joint positions (T, 23, 3), metres."""
    if poses.ndim != 3 or root.shape != (poses.shape[0], 3):
        raise ValueError(f"poses (T, 22, 3) and root (T, 3) expected, got {poses.shape} and {root.shape}")
    norms = np.linalg.norm(poses, axis=-1, keepdims=True)
    return forward_kinematics(poses / np.maximum(norms, 1e-8), np.asarray(bone_lengths_m), root)


def zero_start(positions: np.ndarray) -> np.ndarray:
    """World positions with the frame-0 root subtracted (Bailando's feature input)."""
    return positions - positions[:1, ROOT_JOINT : ROOT_JOINT + 1, :]


# ---------------------------------------------------------------- kinetic features

@dataclass(frozen=True)
class KineticConfig:
    fps: float = MOTION_FPS
    sliding_window: int = 2  # the reference's default
    up_axis: int = UP_AXIS


def _window_mean(values: np.ndarray, first: int, last: int, centres: np.ndarray, half: int) -> np.ndarray:
    """Mean of values[k − first] over k in [c − half, c + half] ∩ [first, last], per centre c."""
    csum = np.concatenate([np.zeros_like(values[:1]), np.cumsum(values, axis=0)])
    lo = np.maximum(first, centres - half)
    hi = np.minimum(last, centres + half)
    count = (hi - lo + 1).astype(values.dtype)
    total = csum[hi - first + 1] - csum[lo - first]
    return total / count.reshape((-1,) + (1,) * (values.ndim - 1))


def kinetic_features(positions: np.ndarray, cfg: KineticConfig = KineticConfig()) -> np.ndarray:
    """(T, J, D) positions → (3·J,) [KE horizontal, KE vertical, energy expenditure] per joint.

    Works for 2D keypoints too (D = 2, up_axis 1 = the image's vertical).
    """
    if positions.ndim != 3 or positions.shape[0] < 3:
        raise ValueError(f"kinetic features need (T >= 3, J, D) positions, got {positions.shape}")
    pos = positions.astype(np.float64)
    frames = pos.shape[0]
    dt = 1.0 / cfg.fps
    centres = np.arange(1, frames)  # frames i = 1 … T−1, as the reference loops
    step = pos[1:] - pos[:-1]  # (T−1, J, D): index k−1 holds p[k] − p[k−1]
    velocity = _window_mean(step, 1, frames - 1, centres, cfg.sliding_window) / dt
    horizontal_axes = [a for a in range(pos.shape[2]) if a != cfg.up_axis]
    ke_horizontal = np.sum(velocity[..., horizontal_axes] ** 2, axis=-1).mean(axis=0)
    ke_vertical = (velocity[..., cfg.up_axis] ** 2).mean(axis=0)
    second = pos[2:] - 2.0 * pos[1:-1] + pos[:-2]  # (T−2, J, D): index k−1 holds k's second difference
    acceleration = _window_mean(second, 1, frames - 2, centres, cfg.sliding_window) / dt**2
    expenditure = np.linalg.norm(acceleration, axis=-1).mean(axis=0)
    return np.stack([ke_horizontal, ke_vertical, expenditure], axis=-1).reshape(-1).astype(np.float32)


# ---------------------------------------------------------------- geometric features

@dataclass(frozen=True)
class BodyScale:
    """Humerus length, shoulder width, hip width (metres) that scale the thresholds."""

    humerus_m: float
    shoulder_width_m: float
    hip_width_m: float

    @staticmethod
    def from_positions(sequences: list[np.ndarray]) -> "BodyScale":
        """Mean lengths over all frames of (T, 23, 3) position sequences."""
        if not sequences:
            raise ValueError("BodyScale.from_positions needs at least one sequence")
        stacked = np.concatenate([s.reshape(-1, len(JOINT_NAMES), 3) for s in sequences])

        def mean_distance(a: str, b: str) -> float:
            return float(np.linalg.norm(stacked[:, joint_index(a)] - stacked[:, joint_index(b)], axis=-1).mean())

        humerus = 0.5 * (mean_distance("left_shoulder", "left_elbow") + mean_distance("right_shoulder", "right_elbow"))
        return BodyScale(humerus, mean_distance("left_shoulder", "right_shoulder"), mean_distance("left_hip", "right_hip"))


@dataclass(frozen=True)
class GeometricConfig:
    fps: float = MOTION_FPS
    reference_speed_factor: float = 2.0  # the reference's 1/120 s frame time on 60 fps data
    belly_fraction: float = 0.2
    chest_fraction: float = 0.6


NUM_GEOMETRIC = 32


def smpl_points(positions: np.ndarray, cfg: GeometricConfig = GeometricConfig()) -> dict[str, np.ndarray]:
    """The reference's named points as (T, 3) arrays of our positions (mapping in the module doc)."""
    def j(name: str) -> np.ndarray:
        return positions[:, joint_index(name)]

    root = positions[:, ROOT_JOINT]
    neck = 0.5 * (j("left_shoulder") + j("right_shoulder"))
    frames = positions.shape[0]
    y_min = np.zeros((frames, 3))
    y_min[:, UP_AXIS] = positions[:, :, UP_AXIS].min(axis=1)
    up = np.zeros((frames, 3))
    up[:, UP_AXIS] = 1.0
    points = {
        "root": root, "neck": neck,
        "belly": root + cfg.belly_fraction * (neck - root),
        "chest": root + cfg.chest_fraction * (neck - root),
        "zero": np.zeros((frames, 3)), "y_unit": up, "minus_y_unit": -up, "y_min": y_min,
    }
    for side, short in (("left", "l"), ("right", "r")):
        for ours, ref in (("hip", "hip"), ("knee", "knee"), ("ankle", "ankle"), ("toe", "toes"),
                          ("shoulder", "shoulder"), ("elbow", "elbow"), ("wrist", "wrist")):
            points[short + ref] = j(f"{side}_{ours}")
    return points


def _norm(v: np.ndarray) -> np.ndarray:
    return np.linalg.norm(v, axis=-1)


class _Relations:
    """The reference's relation kinds over all frames at once; each returns (T − 1,) bools."""

    def __init__(self, points: dict[str, np.ndarray], speed_scale: float) -> None:
        self.cur = {k: v[1:] for k, v in points.items()}
        self.prev = {k: v[:-1] for k, v in points.items()}
        self.speed_scale = speed_scale  # displacement per frame → the reference's speed unit

    def move(self, j1: str, j2: str, j3: str, j4: str, threshold: float) -> np.ndarray:
        del j4  # the reference measures j3 (module doc)
        c, p = self.cur, self.prev
        velocity = (c[j3] - c[j1]) - (p[j3] - p[j1])
        direction = c[j2] - c[j1]
        return np.sum(velocity * direction, -1) / _norm(direction) * self.speed_scale > threshold

    def nmove(self, j1: str, j2: str, j3: str, j4: str, threshold: float) -> np.ndarray:
        c, p = self.cur, self.prev
        velocity = (c[j4] - c[j1]) - (p[j4] - p[j1])
        direction = np.cross(c[j3] - c[j1], c[j2] - c[j1])
        return np.sum(velocity * direction, -1) / _norm(direction) * self.speed_scale > threshold

    def plane(self, j1: str, j2: str, j3: str, j4: str, threshold: float) -> np.ndarray:
        c = self.cur
        normal = np.cross(c[j3] - c[j1], c[j2] - c[j1])
        return np.sum(normal * (c[j4] - c[j1]), -1) / _norm(normal) > threshold

    def nplane(self, j1: str, j2: str, j3: str, j4: str, threshold: float) -> np.ndarray:
        c = self.cur
        normal = c[j2] - c[j1]
        return np.sum(normal * (c[j4] - c[j3]), -1) / _norm(normal) > threshold

    def angle(self, j1: str, j2: str, j3: str, j4: str, range_deg: tuple[float, float]) -> np.ndarray:
        c = self.cur
        a, b = c[j2] - c[j1], c[j4] - c[j3]
        cosine = np.sum(a * b, -1) / (_norm(a) * _norm(b))
        degrees = np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0)))
        return (degrees > range_deg[0]) & (degrees < range_deg[1])

    def fast(self, j: str, threshold: float) -> np.ndarray:
        return _norm(self.cur[j] - self.prev[j]) * self.speed_scale > threshold


def _relation_list(r: _Relations, s: BodyScale) -> list[Callable[[], np.ndarray]]:
    hl, sw, hw = s.humerus_m, s.shoulder_width_m, s.hip_width_m
    return [
        lambda: r.nmove("neck", "rhip", "lhip", "rwrist", 1.8 * hl),
        lambda: r.nmove("neck", "lhip", "rhip", "lwrist", 1.8 * hl),
        lambda: r.nplane("chest", "neck", "neck", "rwrist", 0.2 * hl),
        lambda: r.nplane("chest", "neck", "neck", "lwrist", 0.2 * hl),
        lambda: r.move("belly", "chest", "chest", "rwrist", 1.8 * hl),
        lambda: r.move("belly", "chest", "chest", "lwrist", 1.8 * hl),
        lambda: r.angle("relbow", "rshoulder", "relbow", "rwrist", (0, 110)),
        lambda: r.angle("lelbow", "lshoulder", "lelbow", "lwrist", (0, 110)),
        lambda: r.nplane("lshoulder", "rshoulder", "lwrist", "rwrist", 2.5 * sw),
        lambda: r.move("lwrist", "rwrist", "rwrist", "lwrist", 1.4 * hl),
        lambda: r.move("rwrist", "root", "lwrist", "root", 1.4 * hl),
        lambda: r.move("lwrist", "root", "rwrist", "root", 1.4 * hl),
        lambda: r.fast("rwrist", 2.5 * hl),
        lambda: r.fast("lwrist", 2.5 * hl),
        lambda: r.plane("root", "lhip", "ltoes", "rankle", 0.38 * hl),
        lambda: r.plane("root", "rhip", "rtoes", "lankle", 0.38 * hl),
        lambda: r.nplane("zero", "y_unit", "y_min", "rankle", 1.2 * hl),
        lambda: r.nplane("zero", "y_unit", "y_min", "lankle", 1.2 * hl),
        lambda: r.nplane("lhip", "rhip", "lankle", "rankle", 2.1 * hw),
        lambda: r.angle("rknee", "rhip", "rknee", "rankle", (0, 110)),
        lambda: r.angle("lknee", "lhip", "lknee", "lankle", (0, 110)),
        lambda: r.fast("rankle", 2.5 * hl),
        lambda: r.fast("lankle", 2.5 * hl),
        lambda: r.angle("neck", "root", "rshoulder", "relbow", (25, 180)),
        lambda: r.angle("neck", "root", "lshoulder", "lelbow", (25, 180)),
        lambda: r.angle("neck", "root", "rhip", "rknee", (50, 180)),
        lambda: r.angle("neck", "root", "lhip", "lknee", (50, 180)),
        lambda: r.plane("rankle", "neck", "lankle", "root", 0.5 * hl),
        lambda: r.angle("neck", "root", "zero", "y_unit", (70, 110)),
        lambda: r.nplane("zero", "minus_y_unit", "y_min", "rwrist", -1.2 * hl),
        lambda: r.nplane("zero", "minus_y_unit", "y_min", "lwrist", -1.2 * hl),
        lambda: r.fast("root", 2.3 * hl),
    ]


def geometric_frames(positions: np.ndarray, scale: BodyScale,
                     cfg: GeometricConfig = GeometricConfig()) -> np.ndarray:
    """(T, 23, 3) positions → (T − 1, 32) booleans, one row per frame 1 … T−1."""
    if positions.ndim != 3 or positions.shape[1:] != (len(JOINT_NAMES), 3) or positions.shape[0] < 2:
        raise ValueError(f"geometric features need (T >= 2, {len(JOINT_NAMES)}, 3) positions, got {positions.shape}")
    with np.errstate(invalid="ignore", divide="ignore"):  # degenerate planes compare False, as in the reference
        relations = _Relations(smpl_points(positions.astype(np.float64), cfg), cfg.fps * cfg.reference_speed_factor)
        return np.stack([f() for f in _relation_list(relations, scale)], axis=-1)


def geometric_features(positions: np.ndarray, scale: BodyScale,
                       cfg: GeometricConfig = GeometricConfig()) -> np.ndarray:
    """(T, 23, 3) positions → (32,) fraction of frames in which each relation holds."""
    return geometric_frames(positions, scale, cfg).mean(axis=0).astype(np.float32)
