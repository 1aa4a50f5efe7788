"""Tiny synthetic datasets in the real file formats (Dance with Melody, AIST++, feature files).

A dancer built from a body-frame template (x = anatomical left, y = up,
z = forward, so forward = left × up as in a right-handed Y-up frame) walks a
curve while turning, swings its arms and bends its knees.
"""
from __future__ import annotations

import json
import pickle
from pathlib import Path

import numpy as np

from danceanyway.data.features import FeatureCache, feature_code_version, write_feature_file

# cm, relative to the root's `center`; index order = canonical joint order.
TEMPLATE_CM = np.array([
    [-5, 67, 0], [5, 67, 0], [0, 17, 0],
    [-17, 47, 0], [-22, 30, 5], [-24, 25, 15], [-25, 22, 27],
    [-10, 5, 0], [-10, -42, 3], [-10, -77, 0], [-8, -83, -6], [-11, -89, 10],
    [17, 47, 0], [22, 30, 5], [24, 25, 15], [25, 22, 27],
    [10, 5, 0], [10, -42, 3], [10, -77, 0], [8, -83, -6], [11, -89, 10],
    [23, 27, 10], [-25, 21, 30],
], dtype=np.float64)
SONG_SECONDS_PER_BEAT = 0.5


def yaw(angle: np.ndarray) -> np.ndarray:
    """(N,) radians → (N, 3, 3) rotations about +Y."""
    c, s = np.cos(angle), np.sin(angle)
    rot = np.zeros(angle.shape + (3, 3))
    rot[:, 0, 0], rot[:, 0, 2], rot[:, 1, 1], rot[:, 2, 0], rot[:, 2, 2] = c, s, 1.0, -s, c
    return rot


def dancer_cm(frames: int, fps: float, phase: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(center (N, 3), root-relative joints (N, 23, 3)) in cm for a turning, swaying dancer."""
    t = np.arange(frames) / fps
    local = np.repeat(TEMPLATE_CM[None], frames, axis=0)
    swing = 8.0 * np.sin(2 * np.pi * 1.0 * t + phase)
    for elbow, hand in ((4, (5, 6, 22)), (13, (14, 15, 21))):
        local[:, list(hand), 2] += swing[:, None]
    local[:, [8, 17], 2] += 3.0 * (1 + np.sin(2 * np.pi * 0.5 * t))[:, None]
    rotated = np.einsum("nij,nkj->nki", yaw(0.4 * t + phase), local)
    center = np.stack([100 * np.sin(0.2 * t), 95 + 2 * np.sin(2 * np.pi * t), 80 * np.cos(0.2 * t)], axis=1)
    return center, rotated


def write_dwm_sequence(folder: Path, frames: int, start_position: int, phase: float = 0.0,
                       audio: bool = True, end_offset: int = 3) -> None:
    """One DANCE_* folder; end_position deliberately disagrees with length (trust N)."""
    folder.mkdir(parents=True, exist_ok=True)
    center, rel = dancer_cm(frames, 25.0, phase)
    (folder / "config.json").write_text(json.dumps({"start_position": start_position,
                                                    "end_position": start_position + frames + end_offset}))
    (folder / "skeletons.json").write_text(json.dumps({
        "length": frames, "center": np.round(center, 3).tolist(), "skeletons": np.round(rel, 3).tolist()}))
    if audio:
        (folder / "audio.mp3").write_bytes(f"not really mp3: {folder.name}".encode())


def song_features(song_seconds: float, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """(rows (F, 73) with column 0 = the song row index, beat times) for a song."""
    rows = int(np.ceil(song_seconds * 10))
    rng = np.random.default_rng(seed)
    motion = rng.normal(size=(rows, 73)).astype(np.float32)
    motion[:, 0] = np.arange(rows)
    beats = np.arange(0.25, song_seconds, SONG_SECONDS_PER_BEAT)
    return motion, beats


def cache_features(cache_dir: Path, audio_path: Path, song_seconds: float, seed: int = 0) -> FeatureCache:
    """Put a song's feature file where the build's cache looks for it."""
    cache = FeatureCache(cache_dir)
    motion, beats = song_features(song_seconds, seed)
    write_feature_file(cache.entry(audio_path, feature_code_version()), motion, beats, song_seconds,
                       60 / SONG_SECONDS_PER_BEAT)
    return cache


def write_aist_dataset(root: Path, sequences: dict[str, int], ignored: tuple[str, ...] = ()) -> None:
    """keypoints3d/<name>.pkl (COCO-17 from the template, 60 fps), splits, ignore list, music."""
    coco_from_canonical = {0: None, 1: 1, 2: 0, 3: 1, 4: 0, 5: 12, 6: 3, 7: 13, 8: 4, 9: 15, 10: 6,
                           11: 16, 12: 7, 13: 17, 14: 8, 15: 18, 16: 9}
    (root / "keypoints3d").mkdir(parents=True)
    (root / "music").mkdir()
    (root / "splits").mkdir()
    for i, (name, frames) in enumerate(sequences.items()):
        center, rel = dancer_cm(frames, 60.0, phase=i)
        world = center[:, None] + rel
        coco = np.stack([world[:, 0:2].mean(axis=1) + [0, 0, 8] if c is None else world[:, c]
                         for c in coco_from_canonical.values()], axis=1)
        with (root / "keypoints3d" / f"{name}.pkl").open("wb") as stream:
            pickle.dump({"keypoints3d": coco + 1.0, "keypoints3d_optim": coco}, stream)
        music = root / "music" / f"{name.split('_')[-2]}.wav"
        music.write_bytes(f"not really wav: {music.name}".encode())
    names = list(sequences)
    held_out = 2 if len(names) >= 3 else 0  # the last two go to val and test
    split_names = {"train": names[:len(names) - held_out], "val": names[len(names) - held_out:][:1],
                   "test": names[len(names) - held_out:][1:]}
    for split, listed in split_names.items():
        (root / "splits" / f"crossmodal_{split}.txt").write_text("".join(n + "\n" for n in listed))
    (root / "ignore_list.txt").write_text("\n".join(ignored) + "\n")
