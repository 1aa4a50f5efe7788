"""Scoring one row of the table: a set of dances (one per test song) against the reference.

Units of evaluation (chosen, see the model card):
- features (kinetic, geometric, 2D kinetic) and PFC are computed per clip: each dance is
  cut into non-overlapping `clip_seconds` clips (10 s; the remainder is dropped, a dance
  shorter than one clip is one clip), so a few test songs still give tens of samples;
- the FID reference is the ground truth of the training split, cut the same way, so the
  "Ground truth" row (the held-out test dances) has a non-zero FID as in the paper;
- BAS is per whole dance against its song's beats (as Bailando scores whole sequences),
  averaged over songs; PFC is averaged over clips; 2D BAS is per clip, because the
  camera is placed anew for every clip (camera.py).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .camera import CameraConfig, project_to_camera
from .features import (
    MOTION_FPS, BodyScale, GeometricConfig, KineticConfig, geometric_features, kinetic_features, zero_start,
)
from .metrics import BeatConfig, beat_align_score, diversity, fid, motion_beats, physical_foot_contact


@dataclass(frozen=True)
class TableConfig:
    fps: float = MOTION_FPS
    clip_seconds: float = 10.0
    camera: CameraConfig = field(default_factory=CameraConfig)

    @property
    def clip_frames(self) -> int:
        return int(round(self.clip_seconds * self.fps))


def cut_clips(positions: np.ndarray, clip_frames: int) -> list[np.ndarray]:
    count = positions.shape[0] // clip_frames
    if count == 0:
        return [positions]
    return [positions[i * clip_frames : (i + 1) * clip_frames] for i in range(count)]


@dataclass
class ClipFeatures:
    kinetic: np.ndarray  # (N, 69)
    geometric: np.ndarray  # (N, 32)
    kinetic_2d: np.ndarray  # (N, 69)
    pfc: np.ndarray  # (N,)


def clip_features(motions: list[np.ndarray], scale: BodyScale, cfg: TableConfig) -> ClipFeatures:
    kin, geo, kin2d, pfc = [], [], [], []
    kin_cfg, geo_cfg = KineticConfig(fps=cfg.fps), GeometricConfig(fps=cfg.fps)
    for motion in motions:
        for clip in cut_clips(motion, cfg.clip_frames):
            clip = zero_start(clip)
            kin.append(kinetic_features(clip, kin_cfg))
            geo.append(geometric_features(clip, scale, geo_cfg))
            kin2d.append(kinetic_features(project_to_camera(clip, cfg.camera), kin_cfg))
            pfc.append(physical_foot_contact(clip))
    return ClipFeatures(np.stack(kin), np.stack(geo), np.stack(kin2d), np.asarray(pfc))


@dataclass
class Reference:
    """Ground-truth statistics every row is measured against.

    Feature dimensions that never vary over the reference clips (ballroom dancers never
    lift a foot 1.2 humerus lengths, and our rigid spine line makes the two belly→chest
    relations constant) are left out of FID and diversity: Bailando's normalization would
    divide them by 1e-10 and any deviation would swamp the other dimensions.
    """

    features: ClipFeatures
    scale: BodyScale
    varying: dict[str, np.ndarray] = field(default_factory=dict)  # feature kind → (D,) bool

    def select(self, kind: str, feats: np.ndarray) -> np.ndarray:
        return feats[:, self.varying[kind]]

    def ref(self, kind: str) -> np.ndarray:
        return self.select(kind, getattr(self.features, kind))


FEATURE_KINDS = ("kinetic", "geometric", "kinetic_2d")


def make_reference(motions: list[np.ndarray], cfg: TableConfig) -> Reference:
    scale = BodyScale.from_positions(motions)
    feats = clip_features(motions, scale, cfg)
    varying = {k: getattr(feats, k).std(axis=0) > 1e-9 for k in FEATURE_KINDS}
    return Reference(feats, scale, varying)


def bas_per_song(motions: list[np.ndarray], beats: list[np.ndarray], cfg: TableConfig) -> list[float]:
    beat_cfg = BeatConfig(fps=cfg.fps)
    scores = []
    for motion, song_beats in zip(motions, beats):
        song_beats = np.asarray(song_beats)
        if (song_beats < motion.shape[0]).any():  # a song without beats inside the dance cannot be scored
            scores.append(beat_align_score(motion, song_beats, beat_cfg))
    return scores


def bas_2d_per_clip(motions: list[np.ndarray], beats: list[np.ndarray], cfg: TableConfig) -> list[float]:
    """BAS of the 2D keypoints, clip by clip (the camera is placed anew for every clip)."""
    beat_cfg = BeatConfig(fps=cfg.fps)
    scores = []
    for motion, song_beats in zip(motions, beats):
        song_beats = np.asarray(song_beats)
        for i, clip in enumerate(cut_clips(motion, cfg.clip_frames)):
            local = song_beats - i * cfg.clip_frames
            local = local[(local >= 0) & (local < len(clip))]
            if local.size:
                scores.append(beat_align_score(project_to_camera(clip, cfg.camera), local, beat_cfg))
    return scores


def score_row(motions: list[np.ndarray], beats: list[np.ndarray], reference: Reference,
              cfg: TableConfig) -> dict[str, float]:
    """Table 1 metrics plus the 2D variants for one set of dances."""
    if len(motions) != len(beats) or not motions:
        raise ValueError(f"score_row: {len(motions)} motions for {len(beats)} beat lists")
    feats = clip_features(motions, reference.scale, cfg)
    bas = bas_per_song(motions, beats, cfg)
    bas_2d = bas_2d_per_clip(motions, beats, cfg)
    many = feats.kinetic.shape[0] >= 2
    nan = float("nan")

    def pair(kind: str) -> tuple[np.ndarray, np.ndarray]:
        return reference.select(kind, getattr(feats, kind)), reference.ref(kind)

    return {
        "fid_k": fid(*pair("kinetic")) if many else nan,
        "fid_g": fid(*pair("geometric")) if many else nan,
        "div_k": diversity(*pair("kinetic")) if many else nan,
        "div_g": diversity(*pair("geometric")) if many else nan,
        "bas": float(np.mean(bas)) if bas else nan,
        "pfc": float(np.mean(feats.pfc)),
        "fid_k_2d": fid(*pair("kinetic_2d")) if many else nan,
        "div_k_2d": diversity(*pair("kinetic_2d")) if many else nan,
        "bas_2d": float(np.mean(bas_2d)) if bas_2d else nan,
        # BAS rises with the number of motion beats (jitter makes many): read it next to their rate
        "motion_beats_per_s": float(sum(len(motion_beats(m, BeatConfig(fps=cfg.fps))) for m in motions)
                                    / (sum(m.shape[0] for m in motions) / cfg.fps)),
        "music_beats_per_s": float(sum(int((np.asarray(b) < m.shape[0]).sum()) for m, b in zip(motions, beats))
                                   / (sum(m.shape[0] for m in motions) / cfg.fps)),
        "clips": int(feats.kinetic.shape[0]),
        "songs": len(motions),
    }
