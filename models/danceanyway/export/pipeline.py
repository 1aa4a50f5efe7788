"""Export a network set (trained checkpoints, or untrained from a config) to public/models/.

Writes bps/rps/traj.onnx, spec.json, seeds.json and fixture.json, and refuses to
write a set whose ONNX outputs differ from PyTorch's by more than the tolerance.
"""
from __future__ import annotations

import os
import shutil
import tempfile
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import onnxruntime as ort
import torch

from danceanyway.data import skeleton as canon
from danceanyway.data.windows import load_windows, resolve_build
from danceanyway.nets import BeatPoseSynthesis, RepletionGenerator, Skeleton, TrajectoryPredictor
from danceanyway.train.configs import STAGES, TrainConfig, preset
from danceanyway.train.loop import load_checkpoint, stage_dir
from danceanyway.train.data import load_dataset
from danceanyway.train.stages import set_audio_stats
from danceanyway.train.synthetic import synthetic_windows

from danceanyway.eval import foot_shape as FS
from danceanyway.eval.generate import key_frame_rows
from danceanyway.eval.sequences import open_dataset

from . import artifacts as A
from .onnx_export import export_onnx, inference_module, model_signatures

TOLERANCE = 1e-4
# Rough adult proportions (m), only for an untrained set exported before the data exists.
PLACEHOLDER_LENGTHS = {"head": 0.48, "shoulder": 0.45, "elbow": 0.3, "wrist": 0.25, "hand": 0.08, "hip": 0.12,
                       "knee": 0.42, "ankle": 0.42, "heel": 0.07, "toe": 0.18, "extra": 0.15}


@dataclass
class NetSet:
    skeleton: Skeleton
    bps: BeatPoseSynthesis
    rps: RepletionGenerator
    traj: TrajectoryPredictor
    training: A.TrainingInfo
    data_root: Path | None

    def by_name(self) -> dict[str, torch.nn.Module]:
        return {"bps": self.bps, "rps": self.rps, "traj": self.traj}


def load_trained(runs: Path, run_name: str, rps_run: str | None = None, allow_unfinished: bool = False,
                 bps_run: str | None = None) -> NetSet:
    """The finished checkpoints of one run (every stage done, unless allow_unfinished:
    then the latest checkpoints, and the spec says how many epochs each had); rps_run
    takes RPS from another run (an ablation retrains RPS only), bps_run BPS (a BPS
    variant; RPS trains on ground-truth beat poses, so it needs no retraining)."""
    ckpts = {}
    from_run = {"bps": bps_run or run_name, "rps": rps_run or run_name, "traj": run_name}
    for stage in STAGES:
        path = stage_dir(runs, from_run[stage], stage) / "ckpt.pt"
        if not path.exists():
            raise FileNotFoundError(f"export: no {stage} checkpoint at {path}; train it first")
        ckpts[stage] = load_checkpoint(path)
        if not ckpts[stage]["progress"].done and not allow_unfinished:
            raise ValueError(f"export: {path} is not finished (epoch {ckpts[stage]['progress'].epoch}); resume training")
    skeleton = Skeleton.from_dict(ckpts["bps"]["skeleton"])
    cfg: TrainConfig = ckpts["rps"]["config"]
    keys = {s: int(getattr(ckpts[s]["config"].bps, "key_subdivision", 1)) for s in ("bps", "rps")}
    if keys["bps"] != keys["rps"]:
        raise ValueError(f"export: BPS (run {from_run['bps']}) puts key poses {keys['bps']} per beat, RPS (run "
                         f"{from_run['rps']}) was trained with {keys['rps']} (bps.key_subdivision): train both alike")
    nets = {"bps": BeatPoseSynthesis(skeleton, ckpts["bps"]["config"].bps),
            "rps": RepletionGenerator(skeleton, cfg.rps),
            "traj": TrajectoryPredictor(skeleton, ckpts["traj"]["config"].traj)}
    for stage, net in nets.items():
        net.load_state_dict(ckpts[stage]["models"][stage])
        net.eval()
    root = Path(ckpts["rps"]["data_root"])
    n_train = len(load_windows(root, "train")["poses"]) if root.exists() else 0
    unfinished = [f"{s} {ckpts[s]['progress'].epoch}/{ckpts[s]['config'].optim(s).epochs}"
                  for s in STAGES if not ckpts[s]["progress"].done]
    training = A.TrainingInfo(
        data=f"Dance with Melody (Tang, Jia & Mao 2018) build {root.name}: {n_train} train windows"
             + (f"; stopped early (epochs done/planned: {', '.join(unfinished)})" if unfinished else ""),
        config=cfg.name + "".join(f" ({s.upper()} from run {r})" for s, r in (("bps", bps_run), ("rps", rps_run)) if r),
        epochs={s: ckpts[s]["progress"].epoch for s in STAGES},
        date=datetime.now(timezone.utc).date().isoformat())
    return NetSet(skeleton, nets["bps"], nets["rps"], nets["traj"], training, root)


def placeholder_lengths(skeleton: Skeleton) -> tuple[float, ...]:
    def length(child: int) -> float:
        name = skeleton.names[child]
        return next(v for k, v in PLACEHOLDER_LENGTHS.items() if k in name)
    return tuple(length(c) for c in skeleton.bone_children)


def untrained(config: str, data_root: Path | None, seed: int = 0) -> NetSet:
    """Random-weight networks of a config; with a dataset, its skeleton and statistics."""
    cfg = preset(config)
    torch.manual_seed(seed)
    if data_root is not None:
        data = load_dataset(data_root)
        skeleton = data.skeleton
    else:
        skeleton = Skeleton.canonical(placeholder_lengths(Skeleton.canonical()))
    bps, rps, traj = BeatPoseSynthesis(skeleton, cfg.bps), RepletionGenerator(skeleton, cfg.rps), TrajectoryPredictor(skeleton, cfg.traj)
    if data_root is not None:
        for net in (bps, rps):
            set_audio_stats(net, data)
        traj.set_stats(torch.from_numpy(data.disp_std))
    training = A.TrainingInfo(data="untrained", config=cfg.name, epochs={s: 0 for s in STAGES},
                              date=datetime.now(timezone.utc).date().isoformat())
    return NetSet(skeleton, bps.eval(), rps.eval(), traj.eval(), training, resolve_build(data_root) if data_root else None)


def seed_bank(data_root: Path | None, count: int = 8) -> tuple[list[A.SeedClip], str]:
    """Real seed clips spread over the train sequences (recorded, not augmented windows)."""
    if data_root is None:
        w = synthetic_windows(count, np.random.default_rng(0))
        return [A.SeedClip(f"synthetic_{i}", "synthetic", w["poses"][i, :20],
                           float(w["root_start"][i, 1]), w["root_disp"][i, :20])
                for i in range(count)], "synthetic (no dataset yet)"
    train = load_windows(data_root, "train")
    names = [str(n) for n in train.get("sequence_names", [])]
    keep = np.flatnonzero(~train["mirrored"] & (train["tempo_factor"] == 1.0) & (train["start_frame"] % 50 == 0))
    if len(keep) == 0:
        raise ValueError(f"seeds: no recorded train window in {data_root}")
    picks = keep[np.unique(np.linspace(0, len(keep) - 1, count).round().astype(int))]  # spread over sequences
    lengths = np.asarray(Skeleton.from_json(resolve_build(data_root) / "skeleton.json").bone_lengths)
    clips = []
    for i in picks:
        seq = names[train["seq_index"][i]] if names else f"seq{train['seq_index'][i]}"
        height = root_height_above_floor(train["poses"][i], train["root_disp"][i], lengths)
        genre = {"C": "cha-cha", "R": "rumba", "T": "tango", "W": "waltz"}.get(seq.split("_")[1] if "_" in seq else "", "")
        clips.append(A.SeedClip(f"{seq}@{int(train['start_frame'][i])}", genre, train["poses"][i, :20], height,
                                train["root_disp"][i, :20]))
    return clips, f"train split of {Path(resolve_build(data_root)).name}"


def root_height_above_floor(poses: np.ndarray, root_disp: np.ndarray, lengths: np.ndarray) -> float:
    """Root height at frame 0 above the window's lowest foot point (the recordings'
    floors are not all at y = 0: some sequences sit 0.35 m higher)."""
    root = np.cumsum(root_disp, axis=0)  # relative to frame 0's root
    joints = canon.forward_kinematics(poses, lengths, root)  # (T, 23, 3)
    feet = [canon.JOINT_NAMES.index(f"{side}_{part}") for side in ("left", "right") for part in ("ankle", "heel", "toe")]
    return float(-joints[:, feet, 1].min())


def fixture_window(data_root: Path | None, subdivision: int = 1, max_keys: int = 20) -> A.FixtureWindow:
    """One val window (or a synthetic one) with its key frames for BPS's `max_keys` tokens."""
    w = None
    if data_root is not None:
        val = load_windows(data_root, "val")
        if len(val["poses"]):
            i = len(val["poses"]) // 2
            w = {k: val[k][i:i + 1] for k in ("audio", "poses", "beat_frames", "beat_count")}
    if w is None:
        w = synthetic_windows(1, np.random.default_rng(1))
    frames, counts = key_frame_rows(w["beat_frames"], w["beat_count"], subdivision, max_keys)
    return A.FixtureWindow(torch.from_numpy(w["audio"]), torch.from_numpy(w["poses"]), torch.from_numpy(frames),
                           int(counts[0]))


def foot_shape(data_root: Path | None, skeleton: Skeleton) -> dict | None:
    """spec.json's `footShape`: the capture's foot ranges on the train split (eval/foot_shape.py),
    or None without a dataset (the engine then leaves the feet as the networks predict them)."""
    if data_root is None:
        return None
    dataset = open_dataset(data_root)
    feet = FS.foot_bones(skeleton.names, skeleton.bone_children, skeleton.bone_lengths)
    shape = FS.measure((dataset.load(name).poses for name in dataset.names("train")), feet)
    return shape.to_dict(f"train split of {Path(dataset.root).name}")


def ort_run(path: Path, inputs: dict[str, torch.Tensor]) -> list[np.ndarray]:
    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    return session.run(None, {k: v.numpy() for k, v in inputs.items()})


def export_set(nets: NetSet, out: Path, seeds: list[A.SeedClip], seed_source: str, window: A.FixtureWindow,
               feet: dict | None = None, tempo_warp: dict | None = None, key_stride: int = 1,
               slim: bool = True) -> dict:
    """Export, check parity on the fixture, write every file; returns the spec (with
    `feet` as its footShape, `tempo_warp` as its tempoWarp and key_stride > 1 as its keyStride;
    `slim`: graphs slimmed, onnx_export.slim_graph).

    Everything is written to a scratch folder beside `out` first and moved in only when
    every check has passed, so a failed export leaves the previous set whole (a set with
    new ONNX files and an old spec.json would fail the app's hash check)."""
    out.mkdir(parents=True, exist_ok=True)
    scratch = Path(tempfile.mkdtemp(prefix=f".{out.name}-export-", dir=out.parent))
    try:
        spec = _export_into(nets, scratch, seeds, seed_source, window, feet, tempo_warp, key_stride, slim)
        for path in sorted(scratch.iterdir()):
            os.replace(path, out / path.name)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return spec


def _export_into(nets: NetSet, out: Path, seeds: list[A.SeedClip], seed_source: str, window: A.FixtureWindow,
                 feet: dict | None, tempo_warp: dict | None = None, key_stride: int = 1, slim: bool = True) -> dict:
    A.check_same_feature_stats(nets.bps, nets.rps)
    sigs = model_signatures(nets.bps, nets.rps)
    inputs = A.fixture_inputs(window, nets.bps, nets.rps, nets.traj)
    files, outputs = {}, {}
    for name, net in nets.by_name().items():
        module = inference_module(name, net).eval()
        path = out / f"{name}.onnx"
        export_onnx(module, sigs[name], path, tuple(inputs[name].values()), slim)
        with torch.no_grad():
            expected = module(*inputs[name].values())
        got = ort_run(path, inputs[name])[0]
        err = float(np.abs(got - expected.numpy()).max())
        if err > TOLERANCE:
            raise ValueError(f"export: {name}.onnx differs from PyTorch by {err:.2e} > {TOLERANCE}")
        files[name] = path
        outputs[name] = {sigs[name].outputs[0].name: expected}
    spec = A.build_spec(nets.skeleton, nets.bps, nets.rps, files, sigs, nets.training)
    if feet is not None:
        spec["footShape"] = feet
    if tempo_warp is not None:
        spec["tempoWarp"] = tempo_warp
    if key_stride != 1:
        spec["keyStride"] = int(key_stride)
    A.write_json(out / "spec.json", spec)
    A.write_json(out / "seeds.json", A.seeds_json(seeds, seed_source))
    A.write_json(out / "fixture.json", A.fixture_json(inputs, outputs, TOLERANCE))
    return spec
