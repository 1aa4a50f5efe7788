"""The training windows as tensors, and the per-stage batches built from them."""
from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from danceanyway.data.windows import load_windows, resolve_build
from danceanyway.nets import Skeleton
from danceanyway.nets.layers import AUDIO_DIM

DEFAULT_DATASET = Path("~/.cache/danceanyway/dataset").expanduser()


@dataclass
class Windows:
    poses: torch.Tensor  # (N, T, bones, 3) unit bone vectors
    root_disp: torch.Tensor  # (N, T, 3) metres/frame
    audio: torch.Tensor  # (N, T, 73) raw features
    beat_frames: torch.Tensor  # (N, K) int64
    beat_count: torch.Tensor  # (N,) int64

    def __len__(self) -> int:
        return self.poses.shape[0]

    def take(self, index: torch.Tensor | list[int], device: torch.device) -> "Windows":
        idx = torch.as_tensor(index, dtype=torch.int64)
        return Windows(*(getattr(self, f)[idx].to(device) for f in self.__dataclass_fields__))

    def repeat(self, draws: int) -> "Windows":
        """Every window `draws` times, draw-major ([w₀…w_B, w₀…w_B, …]), for best-of-draws losses."""
        return Windows(*(getattr(self, f).repeat((draws,) + (1,) * (getattr(self, f).dim() - 1))
                         for f in self.__dataclass_fields__))

    @staticmethod
    def from_arrays(arrays: dict[str, np.ndarray]) -> "Windows":
        return Windows(
            poses=torch.from_numpy(arrays["poses"].astype(np.float32)),
            root_disp=torch.from_numpy(arrays["root_disp"].astype(np.float32)),
            audio=torch.from_numpy(arrays["audio"].astype(np.float32)),
            beat_frames=torch.from_numpy(arrays["beat_frames"].astype(np.int64)),
            beat_count=torch.from_numpy(arrays["beat_count"].astype(np.int64)),
        )


@dataclass
class Dataset:
    root: Path
    skeleton: Skeleton
    audio_mean: np.ndarray  # (73,)
    audio_std: np.ndarray  # (73,)
    disp_std: np.ndarray  # (3,) metres/frame, over the train split's frames ≥ 1
    train: Windows
    val: Windows
    train_genres: np.ndarray | None = None  # (N,) str, each train window's genre (splits.json), if known
    val_genres: np.ndarray | None = None


def window_genres(build: Path, arrays: dict[str, np.ndarray]) -> np.ndarray | None:
    """Each window's genre from splits.json's `genres` map and the window's sequence, else None."""
    path = build / "splits.json"
    genres = json.loads(path.read_text()).get("genres") if path.is_file() else None
    if not isinstance(genres, dict) or "sequence_names" not in arrays or "seq_index" not in arrays:
        return None
    names = arrays["sequence_names"]
    found = [genres.get(str(names[i])) for i in arrays["seq_index"]]
    return None if any(g is None for g in found) else np.asarray(found, dtype=str)


def sampling_weights(genres: np.ndarray | None, balance: float) -> np.ndarray | None:
    """Per-window draw weights ∝ (windows of its genre)^−balance, summing to 1; None = uniform."""
    if balance == 0.0:
        return None
    if genres is None:
        raise ValueError("sampling.genre_balance needs each window's genre: the build's splits.json has no "
                         "'genres' map for its sequences (rebuild it with `npm run dataset`)")
    if not 0.0 < balance <= 1.0:
        raise ValueError(f"sampling.genre_balance must lie in [0, 1], got {balance}")
    _, index, counts = np.unique(genres, return_inverse=True, return_counts=True)
    w = counts[index].astype(np.float64) ** -balance
    return w / w.sum()


def _stats(root: Path, key: str, dim: int, fallback: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """stats.json[key] = {mean, std} (per dimension, over the train split), else fallback's own."""
    path = root / "stats.json"
    node = json.loads(path.read_text()).get(key, {}) if path.is_file() else {}
    if len(node.get("mean", ())) == dim and len(node.get("std", ())) == dim:
        return np.asarray(node["mean"], np.float32), np.asarray(node["std"], np.float32)
    flat = fallback.reshape(-1, dim)
    return flat.mean(axis=0).astype(np.float32), flat.std(axis=0).astype(np.float32)


def load_dataset(root: str | Path | None) -> Dataset:
    """Read a dataset build (or the base folder with its `latest` build)."""
    build = resolve_build(root if root is not None else DEFAULT_DATASET)
    train_arrays = load_windows(build, "train")
    val_arrays = load_windows(build, "val")
    if len(train_arrays["poses"]) == 0:
        raise ValueError(f"{build}: the train split has no windows")
    mean, std = _stats(build, "feature", AUDIO_DIM, train_arrays["audio"])
    _, disp_std = _stats(build, "rootDisp", 3, train_arrays["root_disp"][:, 1:])
    return Dataset(
        root=build, skeleton=Skeleton.from_json(build / "skeleton.json"), audio_mean=mean, audio_std=std,
        disp_std=disp_std, train=Windows.from_arrays(train_arrays), val=Windows.from_arrays(val_arrays),
        train_genres=window_genres(build, train_arrays), val_genres=window_genres(build, val_arrays),
    )


def with_key_frames(data: Dataset, subdivision: int, max_keys: int) -> Dataset:
    """The dataset with each window's beats replaced by its key frames (bps.key_subdivision;
    eval/generate.py key_frames, as the engine does): BPS is trained at, and RPS given, every key."""
    if subdivision == 1 and data.train.beat_frames.shape[1] == max_keys:
        return data
    from danceanyway.eval.generate import key_frame_rows

    def keyed(w: Windows) -> Windows:
        frames, counts = key_frame_rows(w.beat_frames.numpy(), w.beat_count.numpy(), subdivision, max_keys)
        return dataclasses.replace(w, beat_frames=torch.from_numpy(frames), beat_count=torch.from_numpy(counts))

    return dataclasses.replace(data, train=keyed(data.train), val=keyed(data.val))


def beat_mask(w: Windows) -> torch.Tensor:
    """(B, K) 1 = a real beat slot."""
    k = w.beat_frames.shape[1]
    return (torch.arange(k, device=w.beat_frames.device)[None] < w.beat_count[:, None]).float()


def beat_targets(w: Windows) -> torch.Tensor:
    """GT poses at the beat frames (B, K, bones, 3); padded slots hold frame 0's pose."""
    b = torch.arange(len(w), device=w.poses.device)[:, None]
    return w.poses[b, w.beat_frames]


def sparse_poses(w: Windows, seed_frames: int, with_beats: bool) -> tuple[torch.Tensor, torch.Tensor]:
    """RPS input X and mask m: seed frames, plus (with_beats) the GT poses at beats ≥ seed."""
    bsz, t = w.poses.shape[:2]
    mask = torch.zeros(bsz, t, device=w.poses.device)
    mask[:, :seed_frames] = 1.0
    if with_beats:
        real = beat_mask(w) > 0
        rows = torch.arange(bsz, device=mask.device)[:, None].expand_as(w.beat_frames)
        mask[rows[real], w.beat_frames[real]] = 1.0
    return w.poses * mask[..., None, None], mask
