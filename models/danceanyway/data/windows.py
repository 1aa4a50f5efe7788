"""Training windows: 70-frame clips cut from whole sequences, saved per split.

Arrays and shapes are the contract of ARCHITECTURE.md "Training windows".
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .features import FEATURE_DIM
from .motion import root_displacement
from .sequence import DanceSequence
from .skeleton import NUM_BONES

SPLITS = ("train", "val", "test")
WINDOW_SHAPES = {  # per-window shape after the leading N (None: scalar per window)
    "poses": ("frames", NUM_BONES, 3), "root_disp": ("frames", 3), "root_start": (3,),
    "audio": ("frames", FEATURE_DIM), "beat_frames": ("beats",), "beat_count": (),
    "seq_index": (), "start_frame": (), "mirrored": (), "tempo_factor": (),
}


@dataclass(frozen=True)
class WindowConfig:
    frames: int = 70
    stride: int = 10
    seed_frames: int = 20
    max_beats: int = 20


@dataclass
class WindowBatch:
    """Windows cut from one sequence variant, plus how many had beats dropped."""

    arrays: dict[str, np.ndarray]
    truncated: int
    beats_dropped: int


def cut_windows(sequence: DanceSequence, seq_index: int, config: WindowConfig) -> WindowBatch:
    """Every window [s, s + frames) with s = 0, stride, … that fits in the sequence."""
    poses, root = sequence.poses_and_root()
    disp_full = root_displacement(root)
    beats = sequence.beat_frames()
    starts = np.arange(0, sequence.frames - config.frames + 1, config.stride, dtype=np.int64)
    n = len(starts)
    out = {
        "poses": np.empty((n, config.frames, NUM_BONES, 3), np.float32),
        "root_disp": np.empty((n, config.frames, 3), np.float32),
        "root_start": root[starts].astype(np.float32),
        "audio": np.empty((n, config.frames, FEATURE_DIM), np.float32),
        "beat_frames": np.zeros((n, config.max_beats), np.int64),
        "beat_count": np.zeros(n, np.int64),
        "seq_index": np.full(n, seq_index, np.int64),
        "start_frame": starts,
        "mirrored": np.full(n, sequence.mirrored, bool),
        "tempo_factor": np.full(n, sequence.tempo_factor, np.float32),
    }
    truncated = dropped = 0
    for w, start in enumerate(starts):
        stop = start + config.frames
        out["poses"][w] = poses[start:stop]
        out["root_disp"][w] = disp_full[start:stop]
        out["root_disp"][w, 0] = 0.0  # r_0 = 0 within each clip
        out["audio"][w] = sequence.audio[start:stop]
        inside = beats[(beats >= start) & (beats < stop)] - start
        if len(inside) > config.max_beats:
            truncated += 1
            dropped += len(inside) - config.max_beats
            inside = inside[:config.max_beats]
        out["beat_frames"][w, :len(inside)] = inside
        out["beat_count"][w] = len(inside)
    return WindowBatch(arrays=out, truncated=truncated, beats_dropped=dropped)


def empty_windows(config: WindowConfig) -> dict[str, np.ndarray]:
    """Zero windows with the right shapes and dtypes (a split with no sequence)."""
    probe = {"frames": config.frames, "beats": config.max_beats}
    dtypes = {"beat_frames": np.int64, "beat_count": np.int64, "seq_index": np.int64,
              "start_frame": np.int64, "mirrored": bool}
    return {key: np.zeros((0,) + tuple(probe.get(d, d) for d in shape), dtypes.get(key, np.float32))
            for key, shape in WINDOW_SHAPES.items()}


def concat_windows(batches: list[dict[str, np.ndarray]], config: WindowConfig) -> dict[str, np.ndarray]:
    if not batches:
        return empty_windows(config)
    return {key: np.concatenate([b[key] for b in batches]) for key in WINDOW_SHAPES}


def resolve_build(root: str | Path) -> Path:
    """A build folder, or the dataset base whose `latest` link / latest.json names one."""
    root = Path(root).expanduser()
    if (root / "skeleton.json").is_file():
        return root
    if (root / "latest" / "skeleton.json").is_file():
        return (root / "latest").resolve()
    pointer = root / "latest.json"
    if pointer.is_file():
        return root / json.loads(pointer.read_text())["build"]
    raise FileNotFoundError(f"no dataset build at {root} (expected skeleton.json, latest/ or latest.json); "
                            "build one with `python -m danceanyway.data.build`")


def load_windows(root: str | Path, split: str) -> dict[str, np.ndarray]:
    """All windows of one split as arrays (see WINDOW_SHAPES), plus `sequence_names`."""
    if split not in SPLITS:
        raise ValueError(f"unknown split {split!r}; should be one of {', '.join(SPLITS)}")
    path = resolve_build(root) / f"windows_{split}.npz"
    with np.load(path, allow_pickle=False) as data:
        arrays = {key: data[key] for key in data.files}
    missing = [key for key in WINDOW_SHAPES if key not in arrays]
    if missing:
        raise ValueError(f"{path}: missing arrays {missing}")
    n = len(arrays["poses"])
    wrong = [key for key in WINDOW_SHAPES if len(arrays[key]) != n]
    if wrong:
        raise ValueError(f"{path}: arrays {wrong} do not have {n} windows like poses")
    return arrays


def save_windows(path: Path, arrays: dict[str, np.ndarray], sequence_names: list[str]) -> None:
    np.savez(path, **arrays, sequence_names=np.asarray(sequence_names, dtype=str))
