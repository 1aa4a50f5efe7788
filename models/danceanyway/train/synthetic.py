"""A tiny synthetic dataset build in the exact format of ARCHITECTURE.md "Training
windows", for tests and for exporting before real data exists.

Each window dances to one sinusoidal "beat": the bones swing with the beat phase,
the audio features are noisy functions of the same phase, the beat frames are the
phase's zero crossings and the root walks with the phase. So every network has
something learnable and its losses can fall in a few dozen steps.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from danceanyway.data import skeleton as canon
from danceanyway.data.windows import save_windows
from danceanyway.nets.layers import AUDIO_DIM


def _rest_directions() -> np.ndarray:
    """A plausible standing pose as unit bone vectors (bones, 3), Y up."""
    dirs = []
    for child in canon.BONE_CHILDREN:
        name = canon.JOINT_NAMES[child]
        side = 1.0 if name.startswith("left") else -1.0 if name.startswith("right") else 0.0
        if name.startswith("head"):
            v = (0.15 * (1 if name.endswith("b") else -1), 1.0, 0.0)
        elif "shoulder" in name:
            v = (side, 1.6, 0.0)
        elif "hip" in name:
            v = (side, -0.8, 0.0)
        elif any(w in name for w in ("elbow", "wrist", "hand")):
            v = (0.2 * side, -1.0, 0.1)
        elif "toe" in name or "heel" in name:
            v = (0.0, -0.3, 1.0)
        else:
            v = (0.05 * side, -1.0, 0.0)
        dirs.append(v)
    d = np.asarray(dirs, np.float64)
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def synthetic_windows(n: int, rng: np.random.Generator, frames: int = 70, max_beats: int = 20) -> dict[str, np.ndarray]:
    """n windows with every array of the contract (plus tempo_factor)."""
    rest = _rest_directions()
    bones = rest.shape[0]
    amp = rng.normal(0.0, 0.35, size=(bones, 3))
    phase_shift = rng.uniform(0, 2 * np.pi, size=(bones, 1))
    freq = rng.uniform(0.1, 0.2, size=(n, 1))  # beats per frame: 60–120 BPM at 10 fps
    theta = 2 * np.pi * freq * np.arange(frames)[None] + rng.uniform(0, 2 * np.pi, size=(n, 1))  # (N, T)
    swing = np.stack([np.sin(theta[..., None] + phase_shift[None, None, :, 0]),
                      0.5 * np.cos(theta[..., None] + phase_shift[None, None, :, 0]),
                      0.3 * np.sin(2 * theta)[..., None].repeat(bones, -1)], axis=-1)  # (N, T, bones, 3)
    poses = rest[None, None] + amp[None, None] * swing
    poses /= np.linalg.norm(poses, axis=-1, keepdims=True)

    root_disp = 0.02 * np.stack([np.cos(theta), 0.1 * np.sin(2 * theta), np.sin(theta)], axis=-1)
    root_disp[:, 0] = 0.0
    channel = np.arange(AUDIO_DIM)[None, None]
    audio = 3.0 * np.sin(theta[..., None] * (1 + channel % 3) + 0.3 * channel) + 0.3 * rng.normal(size=(n, frames, AUDIO_DIM))
    audio[..., 72] = np.maximum(np.cos(theta), 0.0) ** 4  # onset envelope peaks on the beat

    beat_frames = np.zeros((n, max_beats), np.int64)
    beat_count = np.zeros(n, np.int64)
    for i in range(n):
        wrapped = np.mod(theta[i], 2 * np.pi)
        beats = np.flatnonzero(np.diff(wrapped) < 0) + 1  # the phase wraps: a beat
        beats = beats[:max_beats]
        beat_frames[i, :len(beats)] = beats
        beat_count[i] = len(beats)
    return {
        "poses": poses.astype(np.float32), "root_disp": root_disp.astype(np.float32),
        "root_start": np.stack([rng.normal(0, 1, n), np.full(n, 0.95), rng.normal(0, 1, n)], -1).astype(np.float32),
        "audio": audio.astype(np.float32), "beat_frames": beat_frames, "beat_count": beat_count,
        "seq_index": np.arange(n, dtype=np.int64) // 4, "start_frame": (np.arange(n, dtype=np.int64) % 4) * 10,
        "mirrored": np.zeros(n, bool), "tempo_factor": np.ones(n, np.float32),
    }


def write_synthetic_dataset(root: str | Path, windows: dict[str, int] | None = None, seed: int = 0) -> Path:
    """Write skeleton.json, stats.json, splits.json and windows_{split}.npz under root."""
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    counts = windows or {"train": 32, "val": 8, "test": 8}
    rng = np.random.default_rng(seed)
    lengths = np.full(canon.NUM_BONES, 0.2)
    (root / "skeleton.json").write_text(json.dumps(canon.skeleton_dict(lengths)))
    train = None
    genres: dict[str, str] = {}
    for split, n in counts.items():
        arrays = synthetic_windows(n, rng)
        train = arrays if split == "train" else train
        names = [f"synthetic_{split}_{i}" for i in range(int(arrays["seq_index"].max()) + 1 if n else 0)]
        genres.update({name: "A" if i % 4 == 0 else "B" for i, name in enumerate(names)})  # 1 in 4 sequences is "A"
        save_windows(root / f"windows_{split}.npz", arrays, names)
    flat = train["audio"].reshape(-1, AUDIO_DIM)
    disp = train["root_disp"][:, 1:].reshape(-1, 3)
    (root / "stats.json").write_text(json.dumps({
        "feature": {"mean": flat.mean(0).tolist(), "std": flat.std(0).tolist()},
        "rootDisp": {"mean": disp.mean(0).tolist(), "std": disp.std(0).tolist()}}))
    (root / "splits.json").write_text(json.dumps({**{split: [f"synthetic_{split}"] for split in counts},
                                                  "genres": genres}))
    return root
