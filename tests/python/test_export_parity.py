"""ONNX export: PyTorch and onnxruntime agree (≤ 1e-4), the contract's names and shapes,
web-safe ops only, and a spec / seeds / fixture set that describes the files."""
import hashlib
import json
from pathlib import Path

import numpy as np
import onnx
import pytest
import torch

from danceanyway.export.onnx_export import WEB_OPS, graph_ops
from danceanyway.export.pipeline import NetSet, export_set, fixture_window, ort_run, seed_bank
from danceanyway.nets import RepletionGenerator
from export_fixtures import tiny_net_set

torch.set_num_threads(1)


@pytest.fixture(scope="module", params=[False, True], ids=["plain", "residual"])
def exported(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, NetSet, dict]:
    nets = tiny_net_set(request.param)
    # Non-trivial normalization and BN statistics, so the baked-in buffers are exercised.
    for net in (nets.bps, nets.rps):
        net.audio_enc.norm.set_stats(torch.linspace(-1, 1, 73), torch.linspace(0.5, 2, 73))
    for m in list(nets.bps.modules()) + list(nets.rps.modules()) + list(nets.traj.modules()):
        if isinstance(m, torch.nn.modules.batchnorm._BatchNorm):
            m.running_mean.uniform_(-0.5, 0.5)
            m.running_var.uniform_(0.5, 2.0)
    nets.traj.set_stats(torch.tensor([0.02, 0.005, 0.03]))
    for net in (nets.bps, nets.rps):
        torch.nn.init.normal_(net.out.weight, std=0.1)  # the residual variants start at zero
    out = tmp_path_factory.mktemp("models")
    seeds, source = seed_bank(None, count=3)
    spec = export_set(nets, out, seeds, source, fixture_window(None))
    return out, nets, spec


def _random_inputs(name: str, spec: dict, batch: int, seed: int) -> dict[str, torch.Tensor]:
    g = torch.Generator().manual_seed(seed)
    inputs = {}
    for t in spec["models"][name]["inputs"]:
        dims = [batch if d == "B" else d for d in t["shape"]]
        if t["dtype"] == "int64":
            inputs[t["name"]] = torch.randint(0, 70, dims, generator=g)
        elif "mask" in t["name"]:
            inputs[t["name"]] = (torch.rand(dims, generator=g) > 0.3).float()
        else:
            inputs[t["name"]] = torch.randn(dims, generator=g)
    if name == "bps":
        inputs["seed_beat_mask"] = inputs["beat_mask"] * (inputs["beat_frames"] < 20).float()
    return inputs


@pytest.mark.parametrize("name", ["bps", "rps", "traj"])
@pytest.mark.parametrize("batch", [1, 3])
def test_onnxruntime_matches_pytorch(exported: tuple[Path, NetSet, dict], name: str, batch: int) -> None:
    out, nets, spec = exported
    inputs = _random_inputs(name, spec, batch, seed=batch)
    with torch.no_grad():
        expected = nets.by_name()[name](**inputs)
    expected = expected[0] if isinstance(expected, tuple) else expected
    got = ort_run(out / f"{name}.onnx", inputs)[0]
    assert got.shape == tuple(expected.shape)
    assert np.abs(got - expected.numpy()).max() <= 1e-4


@pytest.mark.parametrize("name", ["bps", "rps", "traj"])
def test_graph_names_shapes_and_ops(exported: tuple[Path, NetSet, dict], name: str) -> None:
    out, _, spec = exported
    model = onnx.load(str(out / f"{name}.onnx"))
    assert model.opset_import[0].version >= 17
    for value, declared in [(v, t) for v, t in zip(model.graph.input, spec["models"][name]["inputs"])] + \
                           [(v, t) for v, t in zip(model.graph.output, spec["models"][name]["outputs"])]:
        dims = [d.dim_param or d.dim_value for d in value.type.tensor_type.shape.dim]
        assert value.name == declared["name"] and dims == declared["shape"]
    assert graph_ops(out / f"{name}.onnx") <= WEB_OPS


def test_spec_describes_the_files(exported: tuple[Path, NetSet, dict]) -> None:
    out, nets, spec = exported
    on_disk = json.loads((out / "spec.json").read_text())
    assert on_disk["models"] == spec["models"]
    for key in ("version", "createdAt", "fps", "windowFrames", "seedFrames", "hopFrames", "maxBeats", "joints",
                "parents", "boneChildren", "boneLengths", "leftRight", "feature", "noise", "models", "training"):
        assert key in on_disk, key
    for name, m in on_disk["models"].items():
        data = (out / m["file"]).read_bytes()
        assert m["bytes"] == len(data) and m["sha256"] == hashlib.sha256(data).hexdigest()
    assert on_disk["joints"][2] == "spine" and on_disk["parents"][2] == -1
    assert [e["name"] for e in on_disk["models"]["bps"]["inputs"]] == \
        ["audio", "beat_frames", "beat_mask", "seed_poses", "seed_beat_mask", "noise"]
    assert np.allclose(on_disk["feature"]["mean"], np.linspace(-1, 1, 73), atol=1e-5)
    assert on_disk["noise"] == {"bps": nets.bps.cfg.noise_dim, "rps": nets.rps.cfg.noise_dim}


def test_fixture_replays_in_onnxruntime(exported: tuple[Path, NetSet, dict]) -> None:
    out, _, _ = exported
    fixture = json.loads((out / "fixture.json").read_text())
    for name, entry in fixture["models"].items():
        inputs = {t["name"]: torch.tensor(t["data"], dtype=torch.int64 if t["dtype"] == "int64" else torch.float32)
                  .reshape(t["shape"]) for t in entry["inputs"]}
        want = np.asarray(entry["outputs"][0]["data"], np.float32).reshape(entry["outputs"][0]["shape"])
        assert np.abs(ort_run(out / f"{name}.onnx", inputs)[0] - want).max() <= fixture["tolerance"]
    seeds = json.loads((out / "seeds.json").read_text())
    assert len(seeds["seeds"]) == 3 and np.asarray(seeds["seeds"][0]["poses"]).shape == (20, 22, 3)


def test_a_failed_export_leaves_the_previous_set_whole(exported: tuple[Path, NetSet, dict], tmp_path: Path) -> None:
    out, nets, _ = exported
    target = tmp_path / "models"
    target.mkdir()
    seeds, source = seed_bank(None, count=3)
    export_set(nets, target, seeds, source, fixture_window(None))
    before = {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in target.iterdir()}
    # An RPS trained on another dataset build: other feature statistics.
    other = RepletionGenerator(nets.skeleton, nets.rps.cfg).eval()
    other.load_state_dict(nets.rps.state_dict())
    other.audio_enc.norm.set_stats(torch.linspace(-1, 1, 73) + 0.01, torch.linspace(0.5, 2, 73))
    torch.nn.init.normal_(other.out.weight, std=0.2)  # and other weights: new ONNX bytes
    mismatched = NetSet(nets.skeleton, nets.bps, other, nets.traj, nets.training, None)
    with pytest.raises(ValueError, match="different feature statistics"):
        export_set(mismatched, target, seeds, source, fixture_window(None))
    after = {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in target.iterdir()}
    assert after == before
    assert [p.name for p in tmp_path.iterdir()] == ["models"]  # no scratch folder left behind
