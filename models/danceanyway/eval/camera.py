"""A fixed perspective camera in front of the dancer, for metrics on 2D keypoints.

Per motion (the table projects each 10 s clip on its own: ballroom dancers cross a floor
of ±10 m, and within 10 s move up to ~5 m towards a camera placed at their start, so a
10 m camera never gets close), the camera stands `distance_m` in front of the frame-0 root, at root height,
along the dancer's frame-0 facing direction (horizontal; from the shoulder and hip lines:
(left − right) × up, the convention ARCHITECTURE.md uses to name the sides), and looks
back at the frame-0 root with a level, Y-up image. It stays fixed while the dancer moves.
Pinhole projection, scaled so that image units are metres at the camera distance:
u = D · x_cam / z_cam, v = D · y_cam / z_cam (u right, v up). Depth is clamped at
`min_depth_m` so a dancer who walks up to the lens cannot blow the numbers up.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..data.skeleton import ROOT_JOINT
from .features import UP_AXIS, joint_index


@dataclass(frozen=True)
class CameraConfig:
    distance_m: float = 10.0
    min_depth_m: float = 1.0


def facing_direction(pose: np.ndarray) -> np.ndarray:
    """(23, 3) positions → unit horizontal facing vector."""
    up = np.zeros(3)
    up[UP_AXIS] = 1.0
    across = (pose[joint_index("left_shoulder")] - pose[joint_index("right_shoulder")]
              + pose[joint_index("left_hip")] - pose[joint_index("right_hip")])
    facing = np.cross(across, up)
    facing[UP_AXIS] = 0.0
    norm = np.linalg.norm(facing)
    if norm < 1e-9:
        raise ValueError("facing direction undefined: shoulders and hips are vertical or coincide")
    return facing / norm


def project_to_camera(positions: np.ndarray, cfg: CameraConfig = CameraConfig()) -> np.ndarray:
    """(T, J, 3) world positions → (T, J, 2) image keypoints of the fixed camera."""
    up = np.zeros(3)
    up[UP_AXIS] = 1.0
    target = positions[0, ROOT_JOINT]
    facing = facing_direction(positions[0])
    camera = target + cfg.distance_m * facing
    forward = -facing  # the camera looks at the dancer
    right = np.cross(forward, up)
    rel = positions - camera
    depth = np.maximum(rel @ forward, cfg.min_depth_m)
    u = cfg.distance_m * (rel @ right) / depth
    v = cfg.distance_m * (rel @ up) / depth
    return np.stack([u, v], axis=-1)
