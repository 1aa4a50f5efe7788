"""The files the web app loads next to the ONNX graphs: spec.json, seeds.json, fixture.json.

Formats (ARCHITECTURE.md "Models (ONNX, opset ≥ 17) and spec JSON"):
- spec.json: the set's contract, checked on load.
- seeds.json: `{version, fps, seedFrames, source, seeds: [{name, genre, poses (20,22,3),
  rootHeight (m, the root's height above the floor at the seed's first frame),
  rootDisp (20,3) m/frame}]}`.
- fixture.json: `{version, tolerance, models: {bps|rps|traj: {inputs, outputs}}}`, each
  tensor `{name, dtype, shape, data (flat, row-major)}`; the window chains BPS → RPS →
  trajectory the way the generation engine does.
"""
from __future__ import annotations

import argparse
import hashlib
import json
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import torch

from danceanyway.nets import BeatPoseSynthesis, RepletionGenerator, Skeleton, TrajectoryPredictor
from danceanyway.nets.layers import CHROMA_SLICE, FeatureNorm, ONSET_INDEX

from .onnx_export import ModelSignature

SPEC_VERSION = "1.0"
FEATURE_LAYOUT = [
    {"name": "mfcc", "offset": 0, "size": 20}, {"name": "mfcc_delta", "offset": 20, "size": 20},
    {"name": "mfcc_delta2", "offset": 40, "size": 20},
    {"name": "chroma_cens", "offset": CHROMA_SLICE[0], "size": CHROMA_SLICE[1] - CHROMA_SLICE[0]},
    {"name": "onset_strength", "offset": ONSET_INDEX, "size": 1},
]
HOP_FRAMES = 50


@dataclass
class TrainingInfo:
    data: str  # "untrained", or what the networks were trained on
    config: str
    epochs: dict[str, int]
    date: str


def sha256_of(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def feature_norm(net: torch.nn.Module) -> FeatureNorm:
    return next(m for m in net.modules() if isinstance(m, FeatureNorm))


def check_same_feature_stats(bps: torch.nn.Module, rps: torch.nn.Module) -> None:
    """The spec carries one feature normalization: BPS and RPS must share it."""
    a, b = feature_norm(bps), feature_norm(rps)
    if not (torch.equal(a.mean, b.mean) and torch.equal(a.std, b.std)):
        gap = float((a.mean - b.mean).abs().max())
        raise ValueError("spec: BPS and RPS were trained with different feature statistics (mean differs by up "
                         f"to {gap:.3g}: a dataset rebuilt between their runs?); retrain one on the other's build")


def build_spec(
    skeleton: Skeleton, bps: BeatPoseSynthesis, rps: RepletionGenerator,
    files: dict[str, Path], sigs: dict[str, ModelSignature], training: TrainingInfo,
) -> dict:
    check_same_feature_stats(bps, rps)
    norm = feature_norm(bps)
    models = {}
    for name, path in files.items():
        models[name] = {
            "file": path.name, "sha256": sha256_of(path), "bytes": path.stat().st_size,
            "inputs": [t.to_dict() for t in sigs[name].inputs], "outputs": [t.to_dict() for t in sigs[name].outputs],
        }
    c = bps.cfg
    return {
        "version": SPEC_VERSION,
        "createdAt": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "fps": 10, "windowFrames": c.window_frames, "seedFrames": c.seed_frames, "hopFrames": HOP_FRAMES,
        "maxBeats": c.max_beats,
        **({"keySubdivision": int(c.key_subdivision)} if getattr(c, "key_subdivision", 1) != 1 else {}),
        **{k: v for k, v in skeleton.to_dict().items() if k != "names"},
        "joints": list(skeleton.names),
        "feature": {"sampleRateHz": 22050, "hop": 512, "frameSize": 2048, "layout": FEATURE_LAYOUT,
                    "mean": [round(float(x), 6) for x in norm.mean], "std": [round(float(x), 6) for x in norm.std]},
        "noise": {"bps": c.noise_dim, "rps": rps.cfg.noise_dim},
        "models": models,
        "training": {"data": training.data, "config": training.config, "epochs": training.epochs, "date": training.date},
    }


@dataclass
class SeedClip:
    name: str
    genre: str
    poses: np.ndarray  # (T_S, bones, 3)
    root_height: float  # metres above the floor at the first seed frame
    root_disp: np.ndarray  # (T_S, 3) metres/frame


def _rounded(a: np.ndarray, digits: int = 5) -> list:
    return np.round(a.astype(np.float64), digits).tolist()


def seeds_json(seeds: list[SeedClip], source: str) -> dict:
    if not seeds:
        raise ValueError("seeds: the seed bank is empty")
    return {
        "version": SPEC_VERSION, "fps": 10, "seedFrames": int(seeds[0].poses.shape[0]), "source": source,
        "seeds": [{"name": s.name, "genre": s.genre, "poses": _rounded(s.poses), "rootHeight": round(float(s.root_height), 4),
                   "rootDisp": _rounded(s.root_disp, 5)} for s in seeds],
    }


def tensor_entry(name: str, t: torch.Tensor) -> dict:
    dtype = "int64" if t.dtype == torch.int64 else "float32"
    data = t.reshape(-1).tolist() if dtype == "int64" else [float(f"{x:.9g}") for x in t.reshape(-1).tolist()]
    return {"name": name, "dtype": dtype, "shape": list(t.shape), "data": data}


def tensor_of_entry(entry: dict) -> np.ndarray:
    """A fixture.json tensor entry (tensor_entry's output) as an array of its dtype and shape."""
    dtypes = {"float32": np.float32, "int64": np.int64}
    return np.asarray(entry["data"], dtype=dtypes[entry["dtype"]]).reshape(entry["shape"])


@dataclass
class FixtureWindow:
    audio: torch.Tensor  # (1, T, 73) raw features
    poses: torch.Tensor  # (1, T, bones, 3) real poses; only the seed frames are used
    beat_frames: torch.Tensor  # (1, K) int64
    beat_count: int


def fixture_inputs(
    window: FixtureWindow, bps: BeatPoseSynthesis, rps: RepletionGenerator, traj: TrajectoryPredictor, seed: int = 0
) -> dict[str, dict[str, torch.Tensor]]:
    """Inputs of each model for one window, chained as the generation engine does."""
    g = torch.Generator().manual_seed(seed)
    c = bps.cfg
    k = window.beat_frames.shape[1]
    beat_mask = (torch.arange(k)[None] < window.beat_count).float()
    seed_mask = beat_mask * (window.beat_frames < c.seed_frames).float()
    bps_in = {"audio": window.audio, "beat_frames": window.beat_frames, "beat_mask": beat_mask,
              "seed_poses": window.poses[:, :c.seed_frames].contiguous(), "seed_beat_mask": seed_mask,
              "noise": torch.randn(1, k, c.noise_dim, generator=g)}
    with torch.no_grad():
        beat_poses = bps.eval()(**bps_in)
    t = window.audio.shape[1]
    x = torch.zeros_like(window.poses)
    m = torch.zeros(1, t)
    x[:, :c.seed_frames] = window.poses[:, :c.seed_frames]
    m[:, :c.seed_frames] = 1.0
    for slot in range(window.beat_count):
        frame = int(window.beat_frames[0, slot])
        if frame >= c.seed_frames:
            x[0, frame], m[0, frame] = beat_poses[0, slot], 1.0
    rps_in = {"audio": window.audio, "poses": x, "pose_mask": m,
              "noise": torch.randn(1, t, rps.cfg.noise_dim, generator=g)}
    with torch.no_grad():
        poses_out = rps.eval()(**rps_in)[0]
    return {"bps": bps_in, "rps": rps_in, "traj": {"poses": poses_out}}


def fixture_json(inputs: dict[str, dict[str, torch.Tensor]], outputs: dict[str, dict[str, torch.Tensor]], tolerance: float) -> dict:
    return {
        "version": SPEC_VERSION, "tolerance": tolerance,
        "models": {name: {"inputs": [tensor_entry(k, v) for k, v in inputs[name].items()],
                          "outputs": [tensor_entry(k, v) for k, v in outputs[name].items()]} for name in inputs},
    }


def write_json(path: Path, content: dict) -> None:
    path.write_text(json.dumps(content, separators=(",", ":")) + "\n")


def set_cli(prog: str, doc: str | None) -> argparse.ArgumentParser:
    """The parser of a command that works on exported sets in place (slim, swap, switches):
    its module doc as the help, and the sets' folders as the positional arguments."""
    p = argparse.ArgumentParser(prog=prog, description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("folders", type=Path, nargs="+", help="exported sets (public/models, models/eval/ablations/*)")
    return p
