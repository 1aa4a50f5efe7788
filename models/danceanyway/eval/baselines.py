"""Baselines for the table: real motion on the wrong song, random training clips, a still pose.

Each baseline gives, per test song, a motion of the song's length (world positions) and
the beats it is scored against, exactly like a model's dance.
"""
from __future__ import annotations

import numpy as np

from ..data.skeleton import NUM_BONES
from .features import world_positions
from .sequences import Sequence


def wrong_song_beats(test: list[Sequence]) -> list[np.ndarray]:
    """Song i's beats for the motion of sequence i + 1 (a shifted pairing), cut to that motion.

    With a single test sequence the beats are shifted by half its median beat period instead.
    """
    if len(test) == 1:
        beats = test[0].beat_frames
        half = int(round(np.median(np.diff(beats)) / 2)) if len(beats) > 1 else 1
        shifted = beats + max(half, 1)
        return [shifted[shifted < test[0].frames]]
    out = []
    for i, seq in enumerate(test):
        song = test[(i + 1) % len(test)].beat_frames
        out.append(song[song < seq.frames])
    return out


def random_training_clips(lengths: list[int], train: list[Sequence], bone_lengths_m: np.ndarray,
                          clip_frames: int, rng: np.random.Generator) -> list[np.ndarray]:
    """Per length: consecutive random clip_frames-long training clips, the root path continued."""
    usable = [s for s in train if s.frames >= clip_frames]
    if not usable:
        raise ValueError(f"random clips: no training sequence has {clip_frames} frames")
    motions = []
    for frames in lengths:
        pieces, root_at = [], None
        while sum(len(p) for p in pieces) < frames:
            seq = usable[int(rng.integers(len(usable)))]
            start = int(rng.integers(seq.frames - clip_frames + 1))
            clip = world_positions(seq.poses[start : start + clip_frames], seq.root[start : start + clip_frames],
                                   bone_lengths_m)
            if root_at is not None:  # carry on from where the last clip stopped, on the floor plane
                offset = root_at - clip[0, 2]
                offset[1] = 0.0
                clip = clip + offset
            root_at = clip[-1, 2].copy()
            pieces.append(clip)
        motions.append(np.concatenate(pieces)[:frames])
    return motions


def mean_pose(train: list[Sequence]) -> np.ndarray:
    """(22, 3) mean unit bone direction over all training frames, renormalized."""
    total = np.zeros((NUM_BONES, 3))
    for seq in train:
        total += seq.poses.astype(np.float64).sum(axis=0)
    return total / np.linalg.norm(total, axis=-1, keepdims=True)


def still_mean_pose(lengths: list[int], train: list[Sequence], bone_lengths_m: np.ndarray) -> list[np.ndarray]:
    """Per length: the mean pose held still at the mean training root height."""
    pose = mean_pose(train)
    height = float(np.mean(np.concatenate([s.root[:, 1] for s in train])))
    motions = []
    for frames in lengths:
        root = np.zeros((frames, 3))
        root[:, 1] = height
        motions.append(world_positions(np.repeat(pose[None], frames, axis=0), root, bone_lengths_m))
    return motions
