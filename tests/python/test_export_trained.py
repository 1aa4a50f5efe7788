"""Export from training checkpoints: finished runs, unfinished ones only on request, ablations."""
import json
from pathlib import Path

import pytest
import torch

from danceanyway.export.__main__ import main as export_main
from danceanyway.export.swap import main as swap_main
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


def train_variant(root: Path, runs: Path, run: str, epochs: int, seed: int, stage: str = "bps") -> None:
    """A one-stage run of the tiny config beside the fixture's run (another seed and length)."""
    cfg = tiny()
    cfg.optim(stage).epochs = epochs
    cfg.run.seed = seed
    loop.train_stage(stage, cfg, load_dataset(root), run, runs, progress_bar=False)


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
    train_variant(root, runs, "variant", epochs=2, seed=5)
    base = ["--run-name", "run", "--runs-dir", str(runs), "--data", str(root), "--allow-unfinished"]
    export_main(base + ["--out", str(tmp_path / "a")])
    export_main(base + ["--bps-run", "variant", "--out", str(tmp_path / "b")])
    a, b = (json.loads((tmp_path / x / "spec.json").read_text()) for x in "ab")
    assert a["models"]["bps"]["sha256"] != b["models"]["bps"]["sha256"]
    for name in ("rps", "traj"):
        assert a["models"][name]["sha256"] == b["models"][name]["sha256"]
    assert b["training"]["config"] == "tiny (BPS from run variant)" and b["training"]["epochs"]["bps"] == 2


@pytest.mark.parametrize("stage", ["bps", "rps"])
def test_swap_puts_one_network_of_a_run_into_an_exported_set(trained: tuple[Path, Path], tmp_path: Path,
                                                              stage: str) -> None:
    """export.swap: the set's other graphs stay byte for byte, the swapped one becomes the one
    a whole export with --bps-run / --rps-run writes, and a network that does not fit the spec
    is refused."""
    root, runs = trained
    other = {"bps": "rps", "rps": "bps"}[stage]
    train_variant(root, runs, f"swapped-{stage}", epochs=1, seed=7, stage=stage)
    base = ["--run-name", "run", "--runs-dir", str(runs), "--data", str(root), "--allow-unfinished"]
    export_main(base + ["--out", str(tmp_path / "set")])
    export_main(base + [f"--{stage}-run", f"swapped-{stage}", "--out", str(tmp_path / "whole")])
    before = {p.name: p.read_bytes() for p in (tmp_path / "set").iterdir()}
    swap = ["--stage", stage, "--run", f"swapped-{stage}", "--runs-dir", str(runs), str(tmp_path / "set")]
    swap_main(swap)
    after = {p.name: p.read_bytes() for p in (tmp_path / "set").iterdir()}
    assert after[f"{other}.onnx"] == before[f"{other}.onnx"] and after["traj.onnx"] == before["traj.onnx"]
    assert after[f"{stage}.onnx"] != before[f"{stage}.onnx"]
    assert after[f"{stage}.onnx"] == (tmp_path / "whole" / f"{stage}.onnx").read_bytes()
    spec, whole = (json.loads((tmp_path / x / "spec.json").read_text()) for x in ("set", "whole"))
    assert spec["models"] == whole["models"]
    assert spec["createdAt"] >= json.loads(before["spec.json"])["createdAt"]
    assert spec["training"]["config"] == f"tiny ({stage.upper()} from run swapped-{stage})"
    assert spec["training"]["epochs"][stage] == 1
    fixture, fixture_whole = (json.loads((tmp_path / x / "fixture.json").read_text()) for x in ("set", "whole"))
    assert fixture["models"][stage]["outputs"] == fixture_whole["models"][stage]["outputs"]
    assert fixture["models"][other] == json.loads(before["fixture.json"])["models"][other]
    spec["noise"][stage] += 1
    (tmp_path / "set" / "spec.json").write_text(json.dumps(spec))
    with pytest.raises(SystemExit, match=f"noise.{stage}"):
        swap_main(swap)
    assert (tmp_path / "set" / f"{stage}.onnx").read_bytes() == after[f"{stage}.onnx"]
    with pytest.raises(SystemExit, match=f"no {stage.upper()} checkpoint"):
        swap_main(["--stage", stage, "--run", "never-trained", "--runs-dir", str(runs), str(tmp_path / "set")])
