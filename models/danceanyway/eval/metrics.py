"""FID_k / FID_g, diversity, beat alignment (BAS) and physical foot contact (PFC).

- Normalization (Bailando `quantized_metrics`): both feature sets are standardized with
  the ground-truth (reference) set's per-dimension mean and std (std + 1e-10), then
- FID: the Fréchet distance between Gaussians fitted to the two sets (Bailando's
  `calc_fid`: scipy `sqrtm` of Σ₁Σ₂, retried with 1e-5 on the diagonals when not
  finite, imaginary parts dropped).
- Diversity (Div_k, Div_g; "MD" in DanceAnyWay): the mean Euclidean distance over all
  pairs of the (normalized) features (Bailando's `calculate_avg_distance`).
- BAS (Bailando `beat_align_score`): motion beats are the strict local minima of the
  mean joint speed |p[t+1] − p[t]| averaged over joints, Gaussian-smoothed with
  σ = 5 frames at 60 fps; BAS = mean over music beats of exp(−d² / (2σ²)), d the
  distance to the nearest motion beat, σ = 3 frames at 60 fps. Both σ are times
  (83 ms and 50 ms) and convert to our grid by fps/60: 0.833 and 0.5 frames at 10 fps.
  Music beats are beat frames round(10·t) of our beat tracker. Positions are world
  positions (the reference feeds its global joints), so a travelling root counts.
- PFC (EDGE `calc_physical_score`): root acceleration (up component clamped at ≥ 0),
  its norm divided by its maximum over the sequence, times the horizontal speeds of the
  two feet (each foot the slower of its ankle and toe), averaged over frames, × 10⁴.
  EDGE measures foot speed as displacement per 30 fps frame; we convert our per-frame
  displacement to metres per 1/30 s (× fps/30) so the scale matches theirs.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy import linalg
from scipy.ndimage import gaussian_filter1d
from scipy.signal import argrelextrema

from ..data.skeleton import ROOT_JOINT
from .features import MOTION_FPS, UP_AXIS, joint_index

REFERENCE_FPS = 60.0


def normalize_by_reference(reference: np.ndarray, *others: np.ndarray) -> list[np.ndarray]:
    """Standardize `reference` and each of `others` with the reference's mean and std."""
    mean = reference.mean(axis=0)
    std = reference.std(axis=0) + 1e-10
    return [(reference - mean) / std] + [(x - mean) / std for x in others]


def frechet_distance(generated: np.ndarray, reference: np.ndarray) -> float:
    """Fréchet distance between Gaussians fitted to (N, D) and (M, D) feature sets."""
    for name, x in (("generated", generated), ("reference", reference)):
        if x.ndim != 2 or x.shape[0] < 2:
            raise ValueError(f"FID needs at least two {name} feature vectors (N, D), got {x.shape}")
    mu_gen, mu_ref = generated.mean(axis=0), reference.mean(axis=0)
    sigma_gen = np.atleast_2d(np.cov(generated, rowvar=False))
    sigma_ref = np.atleast_2d(np.cov(reference, rowvar=False))
    with warnings.catch_warnings():  # singular products are expected (few clips, a still pose)
        warnings.simplefilter("ignore", linalg.LinAlgWarning)
        covmean = linalg.sqrtm(sigma_gen.dot(sigma_ref))
        if not np.isfinite(covmean).all():
            offset = np.eye(sigma_gen.shape[0]) * 1e-5
            covmean = linalg.sqrtm((sigma_gen + offset).dot(sigma_ref + offset))
    covmean = np.real(covmean)
    diff = mu_gen - mu_ref
    return float(diff.dot(diff) + np.trace(sigma_gen) + np.trace(sigma_ref) - 2.0 * np.trace(covmean))


def fid(generated: np.ndarray, reference: np.ndarray) -> float:
    """FID_k / FID_g: both sets normalized by the reference statistics, then Fréchet distance."""
    reference_n, generated_n = normalize_by_reference(reference, generated)
    return frechet_distance(generated_n, reference_n)


def average_pairwise_distance(features: np.ndarray) -> float:
    """Mean Euclidean distance over all unordered pairs of rows of (N, D)."""
    if features.ndim != 2 or features.shape[0] < 2:
        raise ValueError(f"diversity needs at least two feature vectors (N, D), got {features.shape}")
    diff = features[:, None, :] - features[None, :, :]
    distances = np.sqrt(np.sum(diff**2, axis=-1))
    n = features.shape[0]
    return float(distances[np.triu_indices(n, k=1)].mean())


def diversity(features: np.ndarray, reference: np.ndarray) -> float:
    """Div_k / Div_g: mean pairwise distance of features normalized by the reference statistics."""
    _, features_n = normalize_by_reference(reference, features)
    return average_pairwise_distance(features_n)


@dataclass(frozen=True)
class BeatConfig:
    fps: float = MOTION_FPS
    smoothing_sigma_reference_frames: float = 5.0  # Bailando's gaussian_filter sigma at 60 fps
    align_sigma_reference_frames: float = 3.0  # BAS σ at 60 fps

    @property
    def smoothing_sigma_frames(self) -> float:
        return self.smoothing_sigma_reference_frames * self.fps / REFERENCE_FPS

    @property
    def align_sigma_frames(self) -> float:
        return self.align_sigma_reference_frames * self.fps / REFERENCE_FPS


def mean_joint_speed(positions: np.ndarray) -> np.ndarray:
    """(T, J, D) → (T − 1,) mean over joints of |p[t+1] − p[t]| (metres per frame)."""
    return np.linalg.norm(positions[1:] - positions[:-1], axis=-1).mean(axis=1)


def motion_beats(positions: np.ndarray, cfg: BeatConfig = BeatConfig()) -> np.ndarray:
    """Frames of the local minima of the smoothed mean joint speed, (K,) int."""
    if positions.ndim != 3 or positions.shape[0] < 3:
        raise ValueError(f"motion beats need (T >= 3, J, D) positions, got {positions.shape}")
    speed = gaussian_filter1d(mean_joint_speed(positions.astype(np.float64)), cfg.smoothing_sigma_frames)
    return argrelextrema(speed, np.less)[0]


def beat_alignment(music_beat_frames: np.ndarray, motion_beat_frames: np.ndarray,
                   sigma_frames: float) -> float:
    """Mean over music beats of exp(−d² / 2σ²), d = distance to the nearest motion beat."""
    music = np.asarray(music_beat_frames, dtype=np.float64)
    if music.size == 0:
        raise ValueError("beat alignment needs at least one music beat")
    motion = np.asarray(motion_beat_frames, dtype=np.float64)
    if motion.size == 0:
        return 0.0
    nearest = np.min((music[:, None] - motion[None, :]) ** 2, axis=1)
    return float(np.mean(np.exp(-nearest / (2.0 * sigma_frames**2))))


def beat_align_score(positions: np.ndarray, music_beat_frames: np.ndarray,
                     cfg: BeatConfig = BeatConfig()) -> float:
    """BAS of one motion (T, J, D) against its music's beat frames (beats ≥ T are ignored)."""
    music = np.asarray(music_beat_frames)
    music = music[(music >= 0) & (music < positions.shape[0])]
    return beat_alignment(music, motion_beats(positions, cfg), cfg.align_sigma_frames)


@dataclass(frozen=True)
class FootContactConfig:
    fps: float = MOTION_FPS
    reference_fps: float = 30.0  # EDGE's frame rate: foot speed in metres per 1/30 s
    feet: tuple[tuple[str, str], tuple[str, str]] = (("left_ankle", "left_toe"), ("right_ankle", "right_toe"))
    scale: float = 1e4


def physical_foot_contact(positions: np.ndarray, cfg: FootContactConfig = FootContactConfig()) -> float:
    """EDGE's PFC of one (T, 23, 3) world-position motion; lower is better."""
    if positions.ndim != 3 or positions.shape[0] < 3:
        raise ValueError(f"PFC needs (T >= 3, 23, 3) positions, got {positions.shape}")
    pos = positions.astype(np.float64)
    dt = 1.0 / cfg.fps
    root_velocity = (pos[1:, ROOT_JOINT] - pos[:-1, ROOT_JOINT]) / dt
    root_accel = (root_velocity[1:] - root_velocity[:-1]) / dt  # (T − 2, 3)
    root_accel[:, UP_AXIS] = np.maximum(root_accel[:, UP_AXIS], 0.0)
    root_accel = np.linalg.norm(root_accel, axis=-1)
    peak = root_accel.max()
    if peak > 0:
        root_accel = root_accel / peak
    flat = [a for a in range(3) if a != UP_AXIS]
    per_reference_frame = cfg.fps / cfg.reference_fps
    foot_mins = []
    for ankle, toe in cfg.feet:
        points = pos[:, [joint_index(ankle), joint_index(toe)]][..., flat]  # (T, 2, 2)
        speed = np.linalg.norm(points[2:] - points[1:-1], axis=-1) * per_reference_frame  # (T − 2, 2)
        foot_mins.append(speed.min(axis=1))
    return float(np.mean(foot_mins[0] * foot_mins[1] * root_accel) * cfg.scale)
