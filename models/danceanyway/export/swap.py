"""Put one network of a run into exported sets:
python -m danceanyway.export.swap --stage bps|rps|traj --run RUN DIR [DIR ...]

The three networks train apart (METHOD.md: RPS on the data's beat poses, the trajectory
network on the data's poses), so a variant of one needs the others neither retrained nor,
here, re-exported: the run's finished network is exported into each set beside the other
two graphs, which stay byte for byte. It must fit the set's contract (inputs and outputs,
feature normalization, noise width, key placement, skeleton), and its graph must reproduce
the PyTorch network on the set's own fixture inputs for it (the fixture's outputs for that
network are rewritten with PyTorch's, the other entries kept). spec.json gets the graph's
hash and size and names the run. For a machine where the other stages' checkpoints are
not at hand; with them, `python -m danceanyway.export --bps-run RUN` / `--rps-run RUN`
does the same from scratch.
"""
from __future__ import annotations

import json
import re
import shutil
import tempfile
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import torch

from danceanyway.nets import BeatPoseSynthesis, RepletionGenerator, Skeleton, TrajectoryPredictor
from danceanyway.train.loop import DEFAULT_RUNS, load_checkpoint, stage_dir

from . import artifacts as A
from .onnx_export import export_onnx, inference_module, signatures
from .pipeline import TOLERANCE, ort_run

NETS = {"bps": BeatPoseSynthesis, "rps": RepletionGenerator, "traj": TrajectoryPredictor}


@dataclass(frozen=True)
class Loaded:
    """A run's finished network of one stage (eval mode) and what the spec must agree with."""
    stage: str
    net: torch.nn.Module
    skeleton: Skeleton
    key_subdivision: int
    epochs: int
    build: str


def load_stage(runs: Path, run: str, stage: str) -> Loaded:
    path = stage_dir(runs, run, stage) / "ckpt.pt"
    if not path.exists():
        raise SystemExit(f"swap: no {stage.upper()} checkpoint at {path}; train it first "
                         f"(python -m danceanyway.train --stage {stage})")
    ckpt = load_checkpoint(path)
    if not ckpt["progress"].done:
        raise SystemExit(f"swap: {path} is not finished (epoch {ckpt['progress'].epoch}); resume its training")
    skeleton = Skeleton.from_dict(ckpt["skeleton"])
    cfg = ckpt["config"]
    net = NETS[stage](skeleton, getattr(cfg, stage))
    net.load_state_dict(ckpt["models"][stage])
    return Loaded(stage, net.eval(), skeleton, int(getattr(cfg.bps, "key_subdivision", 1)),
                  int(ckpt["progress"].epoch), Path(ckpt["data_root"]).name)


def check_fits(folder: Path, spec: dict, got: Loaded) -> None:
    """Refuses a network that does not fit the set's spec, naming the field."""
    c = got.net.cfg
    sd = got.skeleton.to_dict()
    fits = {"windowFrames": (c.window_frames, spec["windowFrames"]),
            "parents": (list(sd["parents"]), list(spec["parents"])),
            "boneLengths": (list(sd["boneLengths"]), list(spec["boneLengths"]))}
    if got.stage in ("bps", "rps"):
        norm = A.feature_norm(got.net)
        fits["feature.mean"] = ([round(float(x), 6) for x in norm.mean], spec["feature"]["mean"])
        fits["feature.std"] = ([round(float(x), 6) for x in norm.std], spec["feature"]["std"])
        fits[f"noise.{got.stage}"] = (c.noise_dim, spec["noise"][got.stage])
        fits["keySubdivision"] = (got.key_subdivision, int(spec.get("keySubdivision", 1)))
    if got.stage == "bps":
        fits["seedFrames"] = (c.seed_frames, spec["seedFrames"])
        fits["maxBeats"] = (c.max_beats, spec["maxBeats"])
    for field, (have, want) in fits.items():
        if not np.allclose(np.asarray(have, dtype=float), np.asarray(want, dtype=float), atol=1e-6, rtol=0):
            raise SystemExit(f"{folder}/spec.json: {field} is {want}, the {got.stage.upper()} run's {have}: not this "
                             "set's network (train it on the set's dataset build and config, or export the whole set)")


def swap_into(folder: Path, got: Loaded, run: str) -> float:
    """Exports the network into the set in `folder`; returns its largest |ONNX − PyTorch| on the fixture."""
    stage, label = got.stage, got.stage.upper()
    spec_path, fixture_path = folder / "spec.json", folder / "fixture.json"
    spec = json.loads(spec_path.read_text())
    fixture = json.loads(fixture_path.read_text())
    check_fits(folder, spec, got)
    bones = len(spec["boneChildren"])
    sig = signatures(bones, spec["maxBeats"], spec["windowFrames"], spec["seedFrames"], spec["noise"]["bps"],
                     spec["noise"]["rps"])[stage]
    entry = spec["models"][stage]
    if [t.to_dict() for t in sig.inputs] != entry["inputs"] or [t.to_dict() for t in sig.outputs] != entry["outputs"]:
        raise SystemExit(f"{spec_path}: models.{stage} inputs/outputs differ from the run's {label} signature")
    by_name = {e["name"]: e for e in fixture["models"][stage]["inputs"]}
    inputs = {t.name: torch.from_numpy(A.tensor_of_entry(by_name[t.name])) for t in sig.inputs}
    module = inference_module(stage, got.net).eval()
    scratch = Path(tempfile.mkdtemp(prefix=f".{folder.name}-{stage}-", dir=folder.parent))
    try:
        path = scratch / entry["file"]
        export_onnx(module, sig, path, tuple(inputs.values()))
        with torch.no_grad():
            expected = module(*inputs.values())
        err = float(np.abs(ort_run(path, inputs)[0] - expected.numpy()).max())
        if err > TOLERANCE:
            raise SystemExit(f"swap: the exported {label} differs from PyTorch by {err:.2e} > {TOLERANCE}")
        entry["sha256"], entry["bytes"] = A.sha256_of(path), path.stat().st_size
        training = spec["training"]
        config = re.sub(rf" \({label} from run [^)]*\)", "", training["config"])
        training["config"] = f"{config} ({label} from run {run})"
        training["epochs"][stage] = got.epochs
        training["data"] = re.sub(rf"; {label} on build \S+", "", training["data"])
        if got.build not in training["data"]:
            training["data"] += f"; {label} on build {got.build}"
        now = datetime.now(timezone.utc)
        training["date"] = now.date().isoformat()
        spec["createdAt"] = now.isoformat(timespec="seconds")
        fixture["models"][stage]["outputs"] = [A.tensor_entry(sig.outputs[0].name, expected)]
        shutil.move(str(path), folder / entry["file"])
        A.write_json(spec_path, spec)
        A.write_json(fixture_path, fixture)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return err


def main(argv: list[str] | None = None) -> None:
    p = A.set_cli("python -m danceanyway.export.swap", __doc__)
    p.add_argument("--stage", required=True, choices=sorted(NETS))
    p.add_argument("--run", required=True, help="the training run whose network of that stage goes in")
    p.add_argument("--runs-dir", type=Path, default=DEFAULT_RUNS)
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    got = load_stage(args.runs_dir, args.run, args.stage)
    for folder in args.folders:
        err = swap_into(folder, got, args.run)
        print(f"{folder}/{args.stage}.onnx: {args.stage.upper()} of run {args.run} ({got.epochs} epochs), "
              f"{err:.1e} from PyTorch on the fixture")


if __name__ == "__main__":
    main()
