"""Motion processing: low-pass resampling onto the 10 fps grid, units, poses, root path."""
from __future__ import annotations

from fractions import Fraction

import numpy as np
from scipy.signal import resample_poly

from .skeleton import ROOT_JOINT, unit_bones

MOTION_FPS = 10.0
CM_PER_M = 100.0


def rate_ratio(fps_in: float, fps_out: float) -> tuple[int, int]:
    """(up, down) integers with fps_out / fps_in = up / down (25→10: 2/5, 60→10: 1/6)."""
    ratio = Fraction(fps_out / fps_in).limit_denominator(1000)
    return ratio.numerator, ratio.denominator


def resample_frames(frames: np.ndarray, up: int, down: int) -> np.ndarray:
    """Polyphase resampling along axis 0 with scipy's anti-aliasing FIR.

    Output frame k sits at input time k·down/up. Edges are padded by extending
    the line through the end samples, so a drifting root path does not dip
    towards zero at the ends as with zero padding.
    """
    if up == down:
        return frames.copy()
    out = resample_poly(frames, up, down, axis=0, padtype="line")
    return out.astype(frames.dtype, copy=False)


def resample_motion(positions: np.ndarray, fps_in: float, fps_out: float = MOTION_FPS) -> np.ndarray:
    """(N, J, 3) positions at fps_in → (ceil(N·fps_out/fps_in), J, 3) at fps_out."""
    up, down = rate_ratio(fps_in, fps_out)
    return resample_frames(positions, up, down)


def stretch_time(frames: np.ndarray, tempo_factor: float) -> np.ndarray:
    """Play frames tempo_factor times faster (1.05: 5 % faster, fewer frames), low-passed."""
    ratio = Fraction(tempo_factor).limit_denominator(100)
    return resample_frames(frames, ratio.denominator, ratio.numerator)


def poses_and_root(positions_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(T, 23, 3) world positions in metres → unit bones (T, 22, 3), root path (T, 3)."""
    return unit_bones(positions_m), positions_m[:, ROOT_JOINT, :].copy()


def root_displacement(root: np.ndarray) -> np.ndarray:
    """r_t = root(t) − root(t−1), r_0 = 0: (T, 3) → (T, 3)."""
    disp = np.zeros_like(root)
    disp[1:] = root[1:] - root[:-1]
    return disp
