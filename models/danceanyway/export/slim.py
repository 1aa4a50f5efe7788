"""Slim the graphs of exported sets in place: python -m danceanyway.export.slim DIR [DIR ...]

A set exported before graphs were slimmed at export (onnx_export.slim_graph), or whose
training checkpoints are gone, gets the same lean graphs without retraining: each model
named in DIR/spec.json is slimmed in a scratch copy, checked against the set's own
fixture.json (every output within its tolerance of the PyTorch values recorded at
export) and then moved in, with its sha256 and size updated in spec.json. Nothing else
in the set changes; a set already slimmed is left byte for byte as it was.
"""
from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path

import numpy as np
import onnx
import onnxruntime as ort

from . import artifacts as A
from .onnx_export import check_graph, slim_graph


def fixture_error(path: Path, fixture: dict) -> float:
    """Largest |ONNX − fixture| over the model's recorded outputs."""
    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    wanted = [o["name"] for o in fixture["outputs"]]
    got = session.run(wanted, {e["name"]: A.tensor_of_entry(e) for e in fixture["inputs"]})
    return max(float(np.abs(g - A.tensor_of_entry(o)).max()) for g, o in zip(got, fixture["outputs"]))


def _io(path: Path) -> list[tuple[str, list[int | str]]]:
    graph = onnx.load(str(path)).graph
    return [(v.name, [d.dim_param or d.dim_value for d in v.type.tensor_type.shape.dim])
            for v in list(graph.input) + list(graph.output)]


def slim_set(folder: Path) -> dict[str, tuple[int, int]]:
    """Slims every model of the set in `folder`; returns {name: (bytes before, after)}."""
    spec_path, fixture_path = folder / "spec.json", folder / "fixture.json"
    for p in (spec_path, fixture_path):
        if not p.is_file():
            raise SystemExit(f"{p}: not found (an exported set has spec.json and fixture.json beside its models)")
    spec = json.loads(spec_path.read_text())
    fixture = json.loads(fixture_path.read_text())
    tolerance = float(fixture["tolerance"])
    sizes: dict[str, tuple[int, int]] = {}
    scratch = Path(tempfile.mkdtemp(prefix=f".{folder.name}-slim-", dir=folder.parent))
    try:
        staged: dict[str, Path] = {}
        for name, entry in spec["models"].items():
            source = folder / entry["file"]
            if A.sha256_of(source) != entry["sha256"]:
                raise SystemExit(f"{source}: its sha256 is not the one spec.json records; re-export the set")
            target = scratch / entry["file"]
            shutil.copyfile(source, target)
            slim_graph(target)
            check_graph(target)
            if _io(target) != _io(source):
                raise SystemExit(f"{source}: slimming changed its inputs or outputs: {_io(source)} → {_io(target)}")
            if name not in fixture["models"]:
                raise SystemExit(f"{fixture_path}: no fixture for {name}; re-export the set")
            err = fixture_error(target, fixture["models"][name])
            if err > tolerance:
                raise SystemExit(f"{source}: slimmed, it differs from its fixture by {err:.2e} > {tolerance}")
            staged[name] = target
            sizes[name] = (source.stat().st_size, target.stat().st_size)
        for name, target in staged.items():
            entry = spec["models"][name]
            entry["sha256"], entry["bytes"] = A.sha256_of(target), target.stat().st_size
            shutil.move(str(target), folder / entry["file"])
        A.write_json(spec_path, spec)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return sizes


def main(argv: list[str] | None = None) -> None:
    p = A.set_cli("python -m danceanyway.export.slim", __doc__)
    args = p.parse_args(argv)
    for folder in args.folders:
        for name, (before, after) in slim_set(folder).items():
            nodes = len(onnx.load(str(folder / f"{name}.onnx")).graph.node)
            print(f"{folder}/{name}.onnx: {before / 1e6:.2f} → {after / 1e6:.2f} MB, {nodes} nodes")


if __name__ == "__main__":
    main()
