"""Export from training checkpoints: finished runs, unfinished ones only on request, ablations."""
import json
from pathlib import Path

import pytest
import torch

from danceanyway.export.__main__ import main as export_main
from danceanyway.export.swap_bps import main as swap_main
from danceanyway.train import loop
from danceanyway.train.configs import tiny
from danceanyway.train.data import load_dataset
from danceanyway.train.synthetic import write_synthetic_dataset

torch.set_num_threads(1)


@pytest.fixture(scope="module")
def trained(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    root = write_synthetic_dataset(tmp_path_factory.mktemp("dataset"), {"train": 16, "val": 4, "test": 4})
    runs = tmp_path_factory.mktemp("runs")
    data = load_dataset(root)
    cfg = tiny()
    for optim in (cfg.bps_optim, cfg.rps_optim, cfg.traj_optim):
        optim.epochs = 1
    for stage in ("bps", "traj"):
        loop.train_stage(stage, cfg, data, "run", runs, progress_bar=False)
    loop.train_stage("rps", cfg, data, "run", runs, max_steps=1, progress_bar=False)  # unfinished
    return root, runs


def train_bps_variant(root: Path, runs: Path, run: str, epochs: int, seed: int) -> None:
    """A BPS-only run of the tiny config beside the fixture's run (another seed and length)."""
    cfg = tiny()
    cfg.bps_optim.epochs = epochs
    cfg.run.seed = seed
    loop.train_stage("bps", cfg, load_dataset(root), run, runs, progress_bar=False)


def test_unfinished_runs_export_only_when_asked(trained: tuple[Path, Path], tmp_path: Path) -> None:
    root, runs = trained
    args = ["--run-name", "run", "--runs-dir", str(runs), "--data", str(root), "--out", str(tmp_path)]
    with pytest.raises(ValueError, match="not finished"):
        export_main(args)
    export_main(args + ["--allow-unfinished"])
    spec = json.loads((tmp_path / "spec.json").read_text())
    assert spec["training"]["epochs"] == {"bps": 1, "rps": 0, "traj": 1}
    assert "stopped early" in spec["training"]["data"] and spec["training"]["config"] == "tiny"
    assert spec["boneLengths"] == json.loads((root / "skeleton.json").read_text())["boneLengths"]
    seeds = json.loads((tmp_path / "seeds.json").read_text())
    assert seeds["source"].startswith("train split") and 0.5 < seeds["seeds"][0]["rootHeight"] < 2.0


def test_bps_from_another_run(trained: tuple[Path, Path], tmp_path: Path) -> None:
    """--bps-run: BPS from a variant run, RPS and the trajectory from --run-name."""
    root, runs = trained
    train_bps_variant(root, runs, "variant", epochs=2, seed=5)
    base = ["--run-name", "run", "--runs-dir", str(runs), "--data", str(root), "--allow-unfinished"]
    export_main(base + ["--out", str(tmp_path / "a")])
    export_main(base + ["--bps-run", "variant", "--out", str(tmp_path / "b")])
    a, b = (json.loads((tmp_path / x / "spec.json").read_text()) for x in "ab")
    assert a["models"]["bps"]["sha256"] != b["models"]["bps"]["sha256"]
    for name in ("rps", "traj"):
        assert a["models"][name]["sha256"] == b["models"][name]["sha256"]
    assert b["training"]["config"] == "tiny (BPS from run variant)" and b["training"]["epochs"]["bps"] == 2


def test_swap_bps_puts_a_bps_run_into_an_exported_set(trained: tuple[Path, Path], tmp_path: Path) -> None:
    """export.swap_bps: the set's RPS and trajectory stay byte for byte, its BPS becomes the
    one a whole export with --bps-run writes, and a BPS that does not fit the spec is refused."""
    root, runs = trained
    train_bps_variant(root, runs, "swapped", epochs=1, seed=7)
    base = ["--run-name", "run", "--runs-dir", str(runs), "--data", str(root), "--allow-unfinished"]
    export_main(base + ["--out", str(tmp_path / "set")])
    export_main(base + ["--bps-run", "swapped", "--out", str(tmp_path / "whole")])
    before = {p.name: p.read_bytes() for p in (tmp_path / "set").iterdir()}
    swap_main(["--bps-run", "swapped", "--runs-dir", str(runs), str(tmp_path / "set")])
    after = {p.name: p.read_bytes() for p in (tmp_path / "set").iterdir()}
    assert after["rps.onnx"] == before["rps.onnx"] and after["traj.onnx"] == before["traj.onnx"]
    assert after["bps.onnx"] != before["bps.onnx"]
    assert after["bps.onnx"] == (tmp_path / "whole" / "bps.onnx").read_bytes()
    spec, whole = (json.loads((tmp_path / x / "spec.json").read_text()) for x in ("set", "whole"))
    assert spec["models"] == whole["models"]
    assert spec["createdAt"] >= json.loads(before["spec.json"])["createdAt"]
    assert spec["training"]["config"] == "tiny (BPS from run swapped)" and spec["training"]["epochs"]["bps"] == 1
    fixture, fixture_whole = (json.loads((tmp_path / x / "fixture.json").read_text()) for x in ("set", "whole"))
    assert fixture["models"]["bps"] == fixture_whole["models"]["bps"]
    assert fixture["models"]["rps"] == json.loads(before["fixture.json"])["models"]["rps"]
    spec["noise"]["bps"] += 1
    (tmp_path / "set" / "spec.json").write_text(json.dumps(spec))
    with pytest.raises(SystemExit, match="noise.bps"):
        swap_main(["--bps-run", "swapped", "--runs-dir", str(runs), str(tmp_path / "set")])
    assert (tmp_path / "set" / "bps.onnx").read_bytes() == after["bps.onnx"]
    with pytest.raises(SystemExit, match="no BPS checkpoint"):
        swap_main(["--bps-run", "never-trained", "--runs-dir", str(runs), str(tmp_path / "set")])
