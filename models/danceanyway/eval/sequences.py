"""Inputs of the evaluation: dataset sequences, feature folders written by the TS CLI, songs.

The dataset layout is ARCHITECTURE.md "Training windows": `<root>/skeleton.json`,
`splits.json`, `sequences/<name>.npz` (poses (T,22,3), root (T,3), audio (T,73),
beat_frames (K,), genre, audio_path). The feature folder is ARCHITECTURE.md "Feature
file": `features.json` + `motion.f32` (motionFrames × 73 float32 little-endian).
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..data.skeleton import NUM_BONES
from ..data.windows import resolve_build
from .features import world_positions

FEATURE_DIM = 73
DEFAULT_DATASET_PARENT = Path.home() / ".cache" / "danceanyway" / "dataset"


@dataclass
class Sequence:
    """One dance on the 10 fps grid: poses, root path, the song's features and beats."""

    name: str
    poses: np.ndarray  # (T, 22, 3) unit bone vectors
    root: np.ndarray  # (T, 3) root world positions, metres
    audio: np.ndarray  # (T, 73) raw features
    beat_frames: np.ndarray  # (K,) int, beat frames round(10·t) in [0, T)
    genre: str = ""

    @property
    def frames(self) -> int:
        return int(self.poses.shape[0])

    def positions(self, bone_lengths_m: np.ndarray) -> np.ndarray:
        return world_positions(self.poses, self.root, bone_lengths_m)


@dataclass
class Dataset:
    root: Path
    bone_lengths_m: np.ndarray  # (22,)
    splits: dict[str, list[str]]

    def names(self, split: str) -> list[str]:
        if split not in self.splits:
            raise ValueError(f"{self.root / 'splits.json'}: no split {split!r}; has {sorted(self.splits)}")
        return self.splits[split]

    def load(self, name: str) -> Sequence:
        path = self.root / "sequences" / f"{name}.npz"
        if not path.is_file():
            raise FileNotFoundError(f"{path}: sequence listed in splits.json is missing")
        with np.load(path, allow_pickle=False) as z:
            missing = {"poses", "root", "audio", "beat_frames"} - set(z.files)
            if missing:
                raise ValueError(f"{path}: missing arrays {sorted(missing)} (has {sorted(z.files)})")
            poses = z["poses"].astype(np.float32)
            audio = z["audio"].astype(np.float32)
            if poses.shape[1:] != (NUM_BONES, 3) or audio.shape[1:] != (FEATURE_DIM,):
                raise ValueError(f"{path}: poses {poses.shape} / audio {audio.shape}, expected "
                                 f"(T, {NUM_BONES}, 3) / (T, {FEATURE_DIM})")
            frames = min(poses.shape[0], audio.shape[0], z["root"].shape[0])
            beats = z["beat_frames"].astype(np.int64)
            genre = str(z["genre"]) if "genre" in z.files else ""
            return Sequence(name, poses[:frames], z["root"][:frames].astype(np.float32), audio[:frames],
                            beats[(beats >= 0) & (beats < frames)], genre)

    def load_split(self, split: str) -> list[Sequence]:
        return [self.load(n) for n in self.names(split)]


def _split_names(value: object) -> list[str]:
    if isinstance(value, list):
        return [v if isinstance(v, str) else str(v["name"]) for v in value]  # type: ignore[index]
    raise ValueError(f"a split must be a list of sequence names, got {type(value).__name__}")


def open_dataset(root: Path | None = None) -> Dataset:
    """A dataset build folder, or the base whose `latest` names one (default ~/.cache/danceanyway/dataset)."""
    root = resolve_build(root if root is not None else DEFAULT_DATASET_PARENT)
    skeleton = json.loads((root / "skeleton.json").read_text())
    lengths = np.asarray(skeleton["boneLengths"], dtype=np.float64)
    if lengths.shape != (NUM_BONES,):
        raise ValueError(f"{root / 'skeleton.json'}: boneLengths has {lengths.shape}, expected ({NUM_BONES},)")
    raw = json.loads((root / "splits.json").read_text())
    raw = raw.get("splits", raw) if isinstance(raw, dict) else raw
    if not isinstance(raw, dict):
        raise ValueError(f"{root / 'splits.json'}: expected {{split: [names]}}")
    splits = {k: _split_names(v) for k, v in raw.items() if k in ("train", "val", "test")}
    return Dataset(root, lengths, splits)


@dataclass
class SongFeatures:
    """A song's 10 fps features and beats as the TS CLI wrote them."""

    audio: np.ndarray  # (T, 73)
    beat_frames: np.ndarray  # (K,) int
    beat_times_s: np.ndarray  # (K,)
    tempo_bpm: float


def load_feature_dir(folder: Path) -> SongFeatures:
    meta_path = folder / "features.json"
    meta = json.loads(meta_path.read_text())
    fps = float(meta.get("motionFps", 10))
    if fps != 10:
        raise ValueError(f"{meta_path}: motionFps {fps}, the models run at 10")
    motion_file = folder / meta.get("files", {}).get("motion", "motion.f32")
    data = np.fromfile(motion_file, dtype="<f4")
    frames = int(meta["motionFrames"])
    if data.size != frames * FEATURE_DIM:
        raise ValueError(f"{motion_file}: {data.size} floats, expected motionFrames {frames} × {FEATURE_DIM}")
    times = np.asarray(meta["beatTimesSeconds"], dtype=np.float64)
    beats = np.unique(np.floor(times * fps + 0.5).astype(np.int64))  # round half up, as the TS engine
    return SongFeatures(data.reshape(frames, FEATURE_DIM), beats[(beats >= 0) & (beats < frames)], times,
                        float(meta.get("tempoBpm", 0.0)))
