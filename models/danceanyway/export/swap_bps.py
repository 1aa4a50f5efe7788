"""Put a BPS run into exported sets: python -m danceanyway.export.swap_bps --bps-run RUN DIR [DIR ...]

RPS trains on the data's beat poses and the trajectory network on the data's poses
(METHOD.md), so a BPS variant needs neither retrained, and here neither re-exported: the
run's finished BPS is exported into each set beside its RPS and trajectory graphs, which
stay byte for byte. It must fit the set's contract (inputs and outputs, feature
normalization, noise width, key placement, skeleton), and its graph must reproduce the
PyTorch network on the set's own BPS fixture inputs (the fixture's BPS outputs are
rewritten with PyTorch's, its RPS and trajectory entries kept). spec.json gets the graph's
hash and size and names the run. For a fresh machine, where the other stages'
checkpoints are not at hand; with them, `python -m danceanyway.export --bps-run RUN` does
the same from scratch.
"""
from __future__ import annotations

import argparse
import json
import re
import shutil
import tempfile
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import torch

from danceanyway.nets import BeatPoseSynthesis, Skeleton
from danceanyway.train.loop import DEFAULT_RUNS, load_checkpoint, stage_dir

from . import artifacts as A
from .onnx_export import export_onnx, signatures
from .pipeline import TOLERANCE, ort_run


def load_bps(runs: Path, run: str) -> tuple[BeatPoseSynthesis, Skeleton, int, str]:
    """The run's finished BPS (eval mode), its skeleton, its epochs and its dataset build."""
    path = stage_dir(runs, run, "bps") / "ckpt.pt"
    if not path.exists():
        raise SystemExit(f"swap_bps: no BPS checkpoint at {path}; train it first (python -m danceanyway.train --stage bps)")
    ckpt = load_checkpoint(path)
    if not ckpt["progress"].done:
        raise SystemExit(f"swap_bps: {path} is not finished (epoch {ckpt['progress'].epoch}); resume its training")
    skeleton = Skeleton.from_dict(ckpt["skeleton"])
    net = BeatPoseSynthesis(skeleton, ckpt["config"].bps)
    net.load_state_dict(ckpt["models"]["bps"])
    return net.eval(), skeleton, int(ckpt["progress"].epoch), Path(ckpt["data_root"]).name


def check_fits(folder: Path, spec: dict, bps: BeatPoseSynthesis, skeleton: Skeleton) -> None:
    """Refuses a BPS that does not fit the set's spec, naming the field."""
    c = bps.cfg
    norm = A._feature_norm(bps)
    mean = [round(float(x), 6) for x in norm.mean]
    std = [round(float(x), 6) for x in norm.std]
    sd = skeleton.to_dict()
    fits = {
        "windowFrames": (c.window_frames, spec["windowFrames"]), "seedFrames": (c.seed_frames, spec["seedFrames"]),
        "maxBeats": (c.max_beats, spec["maxBeats"]), "noise.bps": (c.noise_dim, spec["noise"]["bps"]),
        "keySubdivision": (int(getattr(c, "key_subdivision", 1)), int(spec.get("keySubdivision", 1))),
        "parents": (list(sd["parents"]), list(spec["parents"])),
        "boneLengths": (list(sd["boneLengths"]), list(spec["boneLengths"])),
        "feature.mean": (mean, spec["feature"]["mean"]), "feature.std": (std, spec["feature"]["std"]),
    }
    for field, (got, want) in fits.items():
        if not np.allclose(np.asarray(got, dtype=float), np.asarray(want, dtype=float), atol=1e-6, rtol=0):
            raise SystemExit(f"{folder}/spec.json: {field} is {want}, the BPS run's {got}: not this set's BPS "
                             "(train it on the set's dataset build and config, or export the whole set)")


def swap_into(folder: Path, bps: BeatPoseSynthesis, skeleton: Skeleton, epochs: int, run: str, build: str) -> float:
    """Exports `bps` into the set in `folder`; returns its largest |ONNX − PyTorch| on the fixture."""
    spec_path, fixture_path = folder / "spec.json", folder / "fixture.json"
    spec = json.loads(spec_path.read_text())
    fixture = json.loads(fixture_path.read_text())
    check_fits(folder, spec, bps, skeleton)
    c = bps.cfg
    sig = signatures(bps.bones, c.max_beats, c.window_frames, c.seed_frames, c.noise_dim, spec["noise"]["rps"])["bps"]
    entry = spec["models"]["bps"]
    if [t.to_dict() for t in sig.inputs] != entry["inputs"] or [t.to_dict() for t in sig.outputs] != entry["outputs"]:
        raise SystemExit(f"{spec_path}: models.bps inputs/outputs differ from the run's BPS signature")
    by_name = {e["name"]: e for e in fixture["models"]["bps"]["inputs"]}
    inputs = {t.name: torch.from_numpy(A.tensor_of_entry(by_name[t.name])) for t in sig.inputs}
    scratch = Path(tempfile.mkdtemp(prefix=f".{folder.name}-bps-", dir=folder.parent))
    try:
        path = scratch / entry["file"]
        export_onnx(bps, sig, path, tuple(inputs.values()))
        with torch.no_grad():
            expected = bps(*inputs.values())
        err = float(np.abs(ort_run(path, inputs)[0] - expected.numpy()).max())
        if err > TOLERANCE:
            raise SystemExit(f"swap_bps: the exported BPS differs from PyTorch by {err:.2e} > {TOLERANCE}")
        entry["sha256"], entry["bytes"] = A.sha256_of(path), path.stat().st_size
        training = spec["training"]
        config = re.sub(r" \(BPS from run [^)]*\)", "", training["config"])
        training["config"] = f"{config} (BPS from run {run})"
        training["epochs"]["bps"] = epochs
        training["data"] = re.sub(r"; BPS on build \S+", "", training["data"])
        if build not in training["data"]:
            training["data"] += f"; BPS on build {build}"
        now = datetime.now(timezone.utc)
        training["date"] = now.date().isoformat()
        spec["createdAt"] = now.isoformat(timespec="seconds")
        fixture["models"]["bps"]["outputs"] = [A._tensor_entry(sig.outputs[0].name, expected)]
        shutil.move(str(path), folder / entry["file"])
        A.write_json(spec_path, spec)
        A.write_json(fixture_path, fixture)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return err


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(prog="python -m danceanyway.export.swap_bps", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--bps-run", required=True)
    p.add_argument("--runs-dir", type=Path, default=DEFAULT_RUNS)
    p.add_argument("folders", type=Path, nargs="+", help="exported sets (public/models, models/eval/ablations/no-rtc, …)")
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    bps, skeleton, epochs, build = load_bps(args.runs_dir, args.bps_run)
    for folder in args.folders:
        err = swap_into(folder, bps, skeleton, epochs, args.bps_run, build)
        print(f"{folder}/bps.onnx: BPS of run {args.bps_run} ({epochs} epochs), {err:.1e} from PyTorch on the fixture")


if __name__ == "__main__":
    main()
