"""Slimmed graphs: the export slims each graph (fewer nodes, the same outputs at any batch),
and `python -m danceanyway.export.slim` slims an exported set in place, checked against the
set's own fixture, its spec's hashes rewritten, a second pass changing nothing."""
import json
import shutil
from pathlib import Path

import numpy as np
import onnx
import pytest
import torch

from danceanyway.export import slim as S
from danceanyway.export.artifacts import sha256_of
from danceanyway.export.onnx_export import SHAPE_ARITHMETIC_OPS
from danceanyway.export.pipeline import NetSet, export_set, fixture_window, ort_run, seed_bank
from export_fixtures import tiny_net_set

torch.set_num_threads(1)
NAMES = ("bps", "rps", "traj")


def _nets() -> NetSet:
    nets = tiny_net_set()
    for net in (nets.bps, nets.rps):
        torch.nn.init.normal_(net.out.weight, std=0.1)
    return nets


@pytest.fixture(scope="module")
def sets(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, NetSet]:
    nets = _nets()
    seeds, source = seed_bank(None, count=3)
    slim, plain = tmp_path_factory.mktemp("slim"), tmp_path_factory.mktemp("plain")
    export_set(nets, slim, seeds, source, fixture_window(None))
    export_set(nets, plain, seeds, source, fixture_window(None), slim=False)
    return slim, plain, nets


def _nodes(path: Path) -> int:
    return len(onnx.load(str(path)).graph.node)


def _inputs(spec: dict, name: str, batch: int) -> dict[str, torch.Tensor]:
    g = torch.Generator().manual_seed(batch)
    out = {}
    for t in spec["models"][name]["inputs"]:
        dims = [batch if d == "B" else d for d in t["shape"]]
        out[t["name"]] = (torch.randint(0, 20, dims, generator=g) if t["dtype"] == "int64"
                          else torch.rand(dims, generator=g).round() if "mask" in t["name"] else torch.randn(dims, generator=g))
    return out


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("batch", [1, 3])
def test_the_export_slims_each_graph_and_keeps_its_outputs(sets: tuple[Path, Path, NetSet], name: str, batch: int) -> None:
    slim, plain, _ = sets
    assert _nodes(slim / f"{name}.onnx") < 0.75 * _nodes(plain / f"{name}.onnx")
    graph = onnx.load(str(slim / f"{name}.onnx")).graph
    producer = {out: node.op_type for node in graph.node for out in node.output}
    shaped = {producer[v.name] for v in graph.value_info}
    assert "MatMul" in shaped  # inferred shapes: sessions are created faster
    assert not shaped & SHAPE_ARITHMETIC_OPS  # none where onnxruntime-web's WebGPU backend would go wrong
    spec = json.loads((slim / "spec.json").read_text())
    inputs = _inputs(spec, name, batch)
    a, b = ort_run(slim / f"{name}.onnx", inputs)[0], ort_run(plain / f"{name}.onnx", inputs)[0]
    assert a.shape[0] == batch
    np.testing.assert_allclose(a, b, atol=1e-4)  # the export's own tolerance against PyTorch


def test_slim_cli_slims_a_set_in_place_and_a_second_pass_changes_nothing(sets: tuple[Path, Path, NetSet], tmp_path: Path,
                                                                         capsys: pytest.CaptureFixture[str]) -> None:
    _, plain, _ = sets
    folder = tmp_path / "models"
    shutil.copytree(plain, folder)
    before = {n: _nodes(folder / f"{n}.onnx") for n in NAMES}
    S.main([str(folder)])
    assert "rps.onnx" in capsys.readouterr().out
    spec = json.loads((folder / "spec.json").read_text())
    for n in NAMES:
        path = folder / spec["models"][n]["file"]
        assert _nodes(path) < 0.75 * before[n]
        assert spec["models"][n]["sha256"] == sha256_of(path)
        assert spec["models"][n]["bytes"] == path.stat().st_size
    fixture = json.loads((folder / "fixture.json").read_text())
    for n in NAMES:
        assert S.fixture_error(folder / f"{n}.onnx", fixture["models"][n]) <= fixture["tolerance"]
    files = {p.name: p.read_bytes() for p in folder.iterdir()}
    S.slim_set(folder)
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == files
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # its scratch folder is gone


def test_slim_cli_refuses_a_set_whose_files_are_not_its_specs(sets: tuple[Path, Path, NetSet], tmp_path: Path) -> None:
    _, plain, _ = sets
    folder = tmp_path / "models"
    shutil.copytree(plain, folder)
    shutil.copyfile(folder / "traj.onnx", folder / "rps.onnx")
    untouched = {p.name: p.read_bytes() for p in folder.iterdir()}
    with pytest.raises(SystemExit, match="rps.onnx: its sha256 is not the one spec.json records"):
        S.slim_set(folder)
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == untouched


def test_slim_cli_refuses_a_graph_its_fixture_does_not_replay(sets: tuple[Path, Path, NetSet], tmp_path: Path) -> None:
    _, plain, _ = sets
    folder = tmp_path / "models"
    shutil.copytree(plain, folder)
    fixture = json.loads((folder / "fixture.json").read_text())
    out = fixture["models"]["traj"]["outputs"][0]
    out["data"] = [v + 1.0 for v in np.asarray(out["data"], dtype=np.float64).ravel().tolist()]
    (folder / "fixture.json").write_text(json.dumps(fixture))
    untouched = {p.name: p.read_bytes() for p in folder.iterdir()}
    with pytest.raises(SystemExit, match="traj.onnx: slimmed, it differs from its fixture"):
        S.slim_set(folder)
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == untouched
