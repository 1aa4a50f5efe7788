"""The training loop on a tiny synthetic dataset: losses fall, runs resume exactly,
SIGTERM checkpoints, ablations change what RPS sees."""
import csv
import os
import signal
from pathlib import Path

import numpy as np
import pytest
import torch

from danceanyway.train import loop
from danceanyway.train.__main__ import main as train_main
from danceanyway.train.configs import AblationConfig, tiny
from danceanyway.train.data import Windows, load_dataset, sparse_poses
from danceanyway.train import losses as L
from danceanyway.train.stages import STAGE_TYPES, BpsStage
from danceanyway.train.synthetic import write_synthetic_dataset

torch.set_num_threads(1)


@pytest.fixture(scope="module")
def dataset_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_synthetic_dataset(tmp_path_factory.mktemp("dataset"), {"train": 32, "val": 8, "test": 4})


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open() as f:
        return list(csv.DictReader(f))


@pytest.mark.parametrize("stage,column,steps", [("bps", "loss", 40), ("rps", "rec", 40), ("traj", "loss", 40)])
def test_losses_fall(dataset_root: Path, tmp_path: Path, stage: str, column: str, steps: int) -> None:
    data = load_dataset(dataset_root)
    loop.train_stage(stage, tiny(), data, "ci", tmp_path, max_steps=steps, progress_bar=False)
    rows = _rows(tmp_path / "ci" / stage / "train_losses.csv")
    assert len(rows) == steps and [int(r["step"]) for r in rows] == list(range(1, steps + 1))
    first = sum(float(r[column]) for r in rows[:5]) / 5
    last = sum(float(r[column]) for r in rows[-5:]) / 5
    assert last < 0.7 * first, (first, last)


def test_resume_continues_exactly(dataset_root: Path, tmp_path: Path) -> None:
    data = load_dataset(dataset_root)
    straight = loop.train_stage("rps", tiny(), data, "a", tmp_path, max_steps=6, progress_bar=False)
    loop.train_stage("rps", tiny(), data, "b", tmp_path, max_steps=4, progress_bar=False)
    resumed = loop.train_stage("rps", tiny(), data, "b", tmp_path, max_steps=2, progress_bar=False)
    a, b = loop.load_checkpoint(straight), loop.load_checkpoint(resumed)
    assert a["progress"].step == b["progress"].step == 6
    for name in ("rps", "disc"):
        for key, value in a["models"][name].items():
            assert torch.allclose(value.float(), b["models"][name][key].float(), atol=1e-6), key
    assert [int(r["step"]) for r in _rows(tmp_path / "b" / "rps" / "train_losses.csv")] == list(range(1, 7))


def test_finishes_its_epochs_and_then_stays_done(dataset_root: Path, tmp_path: Path) -> None:
    data = load_dataset(dataset_root)
    cfg = tiny()
    cfg.bps_optim.epochs = 2
    path = loop.train_stage("bps", cfg, data, "done", tmp_path, progress_bar=False)
    ckpt = loop.load_checkpoint(path)
    assert ckpt["progress"].done and ckpt["progress"].step == 2 * (32 // cfg.bps_optim.batch_size)
    assert len(_rows(tmp_path / "done" / "bps" / "val_losses.csv")) == 2
    again = loop.load_checkpoint(loop.train_stage("bps", cfg, data, "done", tmp_path, progress_bar=False))
    assert again["progress"].step == ckpt["progress"].step


def test_rps_final_epochs_without_the_adversarial_term(dataset_root: Path, tmp_path: Path) -> None:
    """adv_off_epochs: the last epochs log no adversarial loss and leave D untouched; a
    finished run resumed with more epochs and adv_off_epochs trains them that way."""
    data = load_dataset(dataset_root)
    cfg = tiny()
    cfg.rps_optim.epochs = 1
    first = loop.load_checkpoint(loop.train_stage("rps", cfg, data, "adv", tmp_path, progress_bar=False))
    cfg = tiny()
    cfg.rps_optim.epochs = 2
    cfg.loss.adv_off_epochs = 1
    second = loop.load_checkpoint(loop.train_stage("rps", cfg, data, "adv", tmp_path, progress_bar=False))
    assert second["progress"].done and second["progress"].epoch == 2
    rows = _rows(tmp_path / "adv" / "rps" / "train_losses.csv")
    by_epoch = {e: [r for r in rows if int(r["epoch"]) == e] for e in (0, 1)}
    assert by_epoch[0] and by_epoch[1]
    assert all(np.isfinite(float(r["adv"])) for r in by_epoch[0])
    assert all(np.isnan(float(r["adv"])) for r in by_epoch[1])
    for key, value in first["models"]["disc"].items():
        assert torch.equal(value, second["models"]["disc"][key]), key
    assert any(not torch.equal(v, second["models"]["rps"][k]) for k, v in first["models"]["rps"].items())


def test_sigterm_saves_and_stops(dataset_root: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    class SignalledBps(BpsStage):
        def train_step(self, w: Windows, step: int) -> dict[str, float]:
            if step == 2:
                os.kill(os.getpid(), signal.SIGTERM)
            return super().train_step(w, step)

    monkeypatch.setitem(loop.STAGE_TYPES, "bps", SignalledBps)
    before = signal.getsignal(signal.SIGTERM)
    path = loop.train_stage("bps", tiny(), load_dataset(dataset_root), "sig", tmp_path, progress_bar=False)
    ckpt = loop.load_checkpoint(path)
    assert ckpt["progress"].step == 3 and not ckpt["progress"].done
    assert signal.getsignal(signal.SIGTERM) == before


def test_ablation_no_bps_keeps_only_the_seed(dataset_root: Path) -> None:
    w = load_dataset(dataset_root).train.take(list(range(8)), torch.device("cpu"))
    x_full, m_full = sparse_poses(w, 20, with_beats=True)
    x_seed, m_seed = sparse_poses(w, 20, with_beats=False)
    assert m_seed.sum().item() == 8 * 20 and (m_seed[:, 20:] == 0).all()
    late_beats = sum(int(((w.beat_frames[i, :w.beat_count[i]]) >= 20).sum()) for i in range(8))
    assert late_beats > 0 and m_full.sum().item() == 8 * 20 + late_beats
    assert torch.equal(x_full[m_full > 0], w.poses[m_full > 0]) and (x_full[m_full == 0] == 0).all()
    assert AblationConfig.from_name("no-rtc").use_rtc is False


def test_bps_trained_through_the_best_of_several_noise_draws(dataset_root: Path, tmp_path: Path) -> None:
    """--set loss.bps_draws=4: the loss falls, the run keeps the setting, and val logs the one-draw
    loss (comparable with one-draw runs) beside the best-of-draws loss."""
    train_main(["--stage", "bps", "--config", "tiny", "--data", str(dataset_root), "--runs-dir", str(tmp_path),
                "--run-name", "draws", "--set", "loss.bps_draws=4", "--epochs", "10", "--no-progress"])
    ckpt = loop.load_checkpoint(tmp_path / "draws" / "bps" / "ckpt.pt")
    assert ckpt["config"].loss.bps_draws == 4 and ckpt["progress"].done
    rows = _rows(tmp_path / "draws" / "bps" / "train_losses.csv")
    first = sum(float(r["loss"]) for r in rows[:5]) / 5
    last = sum(float(r["loss"]) for r in rows[-5:]) / 5
    assert last < 0.7 * first, (first, last)
    val = _rows(tmp_path / "draws" / "bps" / "val_losses.csv")
    assert len(val) == 10 and all(np.isfinite(float(r["loss"])) and np.isfinite(float(r["best_of_draws"])) for r in val)
    # Picking draws by their facing-removed poses trains too; an unknown way to pick is refused.
    cfg = tiny()
    cfg.loss.bps_draws, cfg.loss.bps_draw_select = 4, "body"
    path = loop.train_stage("bps", cfg, load_dataset(dataset_root), "body", tmp_path, max_steps=3, progress_bar=False)
    assert loop.load_checkpoint(path)["progress"].step == 3
    cfg.loss.bps_draw_select = "sideways"
    with pytest.raises(ValueError, match="world or body"):
        loop.train_stage("bps", cfg, load_dataset(dataset_root), "bad", tmp_path, max_steps=1, progress_bar=False)
    cfg.loss.bps_draw_select, cfg.loss.bps_draws = "world", 0
    with pytest.raises(ValueError, match="at least 1"):
        loop.train_stage("bps", cfg, load_dataset(dataset_root), "none", tmp_path, max_steps=1, progress_bar=False)


def test_rps_trained_through_the_best_of_several_noise_draws(dataset_root: Path, tmp_path: Path) -> None:
    """--set loss.rps_draws=3: the run keeps the setting and its generator loss falls; the
    best draw's loss is at most the one-draw loss of the same step's batch."""
    train_main(["--stage", "rps", "--config", "tiny", "--data", str(dataset_root), "--runs-dir", str(tmp_path),
                "--run-name", "rdraws", "--set", "loss.rps_draws=3", "--set", "loss.moment_weight=0.2",
                "--set", "loss.moment_segment=10", "--epochs", "10", "--no-progress"])
    ckpt = loop.load_checkpoint(tmp_path / "rdraws" / "rps" / "ckpt.pt")
    assert ckpt["config"].loss.rps_draws == 3 and ckpt["progress"].done
    rows = _rows(tmp_path / "rdraws" / "rps" / "train_losses.csv")
    first = sum(float(r["rec"]) for r in rows[:5]) / 5
    last = sum(float(r["rec"]) for r in rows[-5:]) / 5
    assert last < 0.8 * first and all(np.isfinite(float(r["moment"])) for r in rows), (first, last)
    # The stage's best-of-draws loss on one batch: the pick is the closest draw, so with the
    # relax weight 0 it equals the minimum over draws, below their mean.
    data = load_dataset(dataset_root)
    stage = STAGE_TYPES["rps"](ckpt["config"], data)
    stage.run = dict(stage.models)
    w = data.train.take(list(range(4)), torch.device("cpu"))
    drawn = w.repeat(3)
    assert drawn.poses.shape[0] == 12 and torch.equal(drawn.poses[4:8], w.poses)
    torch.manual_seed(0)
    pred, _ = stage._generate(drawn)
    per = stage._weighted(stage._generator_terms(pred, drawn, per_sample=True)).reshape(3, 4)
    assert torch.isclose(L.best_of_draws(per, 0.0), per.min(dim=0).values.mean())
    assert per.min(dim=0).values.mean() < per.mean()
    cfg = tiny()
    cfg.loss.rps_draws = 0
    with pytest.raises(ValueError, match="at least 1"):
        loop.train_stage("rps", cfg, data, "none", tmp_path, max_steps=1, progress_bar=False)


def test_rps_with_the_foot_shape_term(dataset_root: Path, tmp_path: Path) -> None:
    """--set loss.foot_shape_weight=1: the stage measures the train windows' foot ranges,
    logs the term and trains."""
    train_main(["--stage", "rps", "--config", "tiny", "--data", str(dataset_root), "--runs-dir", str(tmp_path),
                "--run-name", "feet", "--set", "loss.foot_shape_weight=1.0", "--epochs", "2", "--no-progress"])
    rows = _rows(tmp_path / "feet" / "rps" / "train_losses.csv")
    assert rows and all(np.isfinite(float(r["foot"])) and float(r["foot"]) >= 0 for r in rows)
    ckpt = loop.load_checkpoint(tmp_path / "feet" / "rps" / "ckpt.pt")
    stage = STAGE_TYPES["rps"](ckpt["config"], load_dataset(dataset_root))
    lo_cos, hi_cos, flex_cos = stage.foot_cosines
    assert -1 <= lo_cos < hi_cos <= 1 and -1 <= flex_cos <= 1


def test_rps_with_the_speed_profile_beside_the_moments(dataset_root: Path, tmp_path: Path) -> None:
    """--set loss.speed_profile_weight: a second moment term per 2 frames, logged beside
    the per-stretch one."""
    train_main(["--stage", "rps", "--config", "tiny", "--data", str(dataset_root), "--runs-dir", str(tmp_path),
                "--run-name", "profile", "--set", "loss.moment_weight=0.2", "--set", "loss.moment_segment=10",
                "--set", "loss.speed_profile_weight=0.2", "--epochs", "2", "--no-progress"])
    rows = _rows(tmp_path / "profile" / "rps" / "train_losses.csv")
    assert rows and all(np.isfinite(float(r["profile"])) and float(r["profile"]) > 0 for r in rows)
    assert all(float(r["profile"]) != float(r["moment"]) for r in rows)


def test_rps_diversity_term_spreads_two_draws(dataset_root: Path, tmp_path: Path) -> None:
    """--set loss.rps_diversity_weight (with rps_draws 2): the hinge on how far the two
    draws of a window lie apart is logged, in [0, 1]; without two draws it is refused."""
    train_main(["--stage", "rps", "--config", "tiny", "--data", str(dataset_root), "--runs-dir", str(tmp_path),
                "--run-name", "diverse", "--set", "loss.rps_draws=2", "--set", "loss.rps_diversity_weight=1.0",
                "--epochs", "2", "--no-progress"])
    rows = _rows(tmp_path / "diverse" / "rps" / "train_losses.csv")
    assert rows and all(0.0 <= float(r["diversity"]) <= 1.0 for r in rows)
    with pytest.raises(ValueError, match="rps_draws"):
        train_main(["--stage", "rps", "--config", "tiny", "--data", str(dataset_root), "--runs-dir", str(tmp_path),
                    "--run-name", "one-draw", "--set", "loss.rps_diversity_weight=1.0", "--epochs", "1", "--no-progress"])


def test_cli_overrides_config_fields_for_a_new_run(dataset_root: Path, tmp_path: Path) -> None:
    from danceanyway.train.__main__ import override

    train_main(["--stage", "bps", "--config", "tiny", "--data", str(dataset_root), "--runs-dir", str(tmp_path),
                "--run-name", "set", "--set", "bps.canonical_heading=true", "--set", "loss.bps_draw_relax=0.2",
                "--max-steps", "2", "--no-progress"])
    cfg = loop.load_checkpoint(tmp_path / "set" / "bps" / "ckpt.pt")["config"]
    assert cfg.bps.canonical_heading is True and cfg.loss.bps_draw_relax == 0.2
    for bad, message in (("bps.nope=1", "no field 'nope'"), ("nothing.x=1", "no config section"),
                         ("bps.canonical_heading=maybe", "not true or false"), ("loss.bps_draws=two", "not an integer"),
                         ("bps.audio=1", "not a number"), ("bps.canonical_heading", "FIELD=VALUE")):
        with pytest.raises(SystemExit, match=message):
            override(tiny(), bad)


def test_cli_trains_an_ablation(dataset_root: Path, tmp_path: Path) -> None:
    train_main(["--stage", "rps", "--config", "tiny", "--data", str(dataset_root), "--runs-dir", str(tmp_path),
                "--ablation", "no-rtc", "--max-steps", "2", "--no-progress"])
    rows = _rows(tmp_path / "tiny-no-rtc" / "rps" / "train_losses.csv")
    assert len(rows) == 2 and "rtc" not in rows[0]


def test_trajectory_comparison_on_trained_variants(dataset_root: Path, tmp_path: Path) -> None:
    from danceanyway.train.compare_traj import compare

    data = load_dataset(dataset_root)
    for stage in ("traj", "traj_ar"):
        loop.train_stage(stage, tiny(), data, "cmp", tmp_path, max_steps=3, progress_bar=False)
    results = compare(tmp_path, "cmp", dataset_root, max_windows=4)
    assert results["windows"] == 4
    assert results["groundTruth"]["rootErrorMeanM"] == 0.0 < results["stillRoot"]["rootErrorMeanM"]
    for stage in ("traj", "traj_ar"):
        assert results[stage]["rootErrorMeanM"] > 0.0 and np.isfinite(results[stage]["footSlidingMps"])


def test_a_second_trainer_of_the_same_run_is_refused(dataset_root: Path, tmp_path: Path) -> None:
    folder = loop.stage_dir(tmp_path, "busy", "bps")
    folder.mkdir(parents=True)
    with loop.run_lock(folder, enabled=True):
        with pytest.raises(RuntimeError, match="being trained by another process"):
            loop.train_stage("bps", tiny(), load_dataset(dataset_root), "busy", tmp_path, max_steps=1, progress_bar=False)
    loop.train_stage("bps", tiny(), load_dataset(dataset_root), "busy", tmp_path, max_steps=1, progress_bar=False)


def test_position_loss_terms_train_every_stage(dataset_root: Path, tmp_path: Path) -> None:
    """The issue-16 switches (FK positions, moments, contact slide, root speed) run in each
    stage, are logged, keep the run's config, and leave the losses finite and falling."""
    terms = ["--set", "loss.fk_weight=0.1", "--set", "loss.moment_weight=0.05",
             "--set", "loss.traj_contact_weight=0.5", "--set", "loss.traj_speed_weight=0.5"]
    for stage in ("bps", "rps", "traj"):
        train_main(["--stage", stage, "--config", "tiny", "--data", str(dataset_root), "--runs-dir", str(tmp_path),
                    "--run-name", "pos", "--epochs", "6", "--no-progress", *terms])
        ckpt = loop.load_checkpoint(tmp_path / "pos" / stage / "ckpt.pt")
        assert ckpt["config"].loss.moment_weight == 0.05 and ckpt["progress"].done
    rps = _rows(tmp_path / "pos" / "rps" / "train_losses.csv")
    assert all(np.isfinite(float(r["fk"])) and np.isfinite(float(r["moment"])) for r in rps)
    val = _rows(tmp_path / "pos" / "rps" / "val_losses.csv")
    assert all(np.isfinite(float(r["moment"])) for r in val)
    for stage, column in (("bps", "loss"), ("traj", "loss")):
        rows = _rows(tmp_path / "pos" / stage / "train_losses.csv")
        first = sum(float(r[column]) for r in rows[:3]) / 3
        last = sum(float(r[column]) for r in rows[-3:]) / 3
        assert np.isfinite(last) and last < first, (stage, first, last)


def test_genre_balance_draws_each_genre_equally_often_and_resumes_exactly(dataset_root: Path, tmp_path: Path) -> None:
    from danceanyway.train.data import sampling_weights

    data = load_dataset(dataset_root)
    genres = data.train_genres
    assert genres is not None and sorted(set(genres.tolist())) == ["A", "B"]
    assert (genres == "A").sum() == 8 and (genres == "B").sum() == 24  # 1 in 4 synthetic sequences is "A"
    assert sampling_weights(genres, 0.0) is None
    w = sampling_weights(genres, 1.0)
    assert w is not None and abs(w[genres == "A"].sum() - 0.5) < 1e-12 and abs(w.sum() - 1) < 1e-12
    half = sampling_weights(genres, 0.5)
    assert half is not None and 0.25 < half[genres == "A"].sum() < 0.5  # 8^½ : 24^½ = 0.366
    with pytest.raises(ValueError, match="genres"):
        sampling_weights(None, 1.0)
    ctx = loop.DistContext(rank=0, world=1, device=torch.device("cpu"))
    uniform = loop._batches(32, ctx, 8, 0, 0)
    drawn = [loop._batches(32, ctx, 8, 0, e, w) for e in range(40)]
    assert all(len(b) == len(uniform) and all(len(x) == 8 for x in b) for b in drawn)
    assert drawn[0] == loop._batches(32, ctx, 8, 0, 0, w) and drawn[0] != drawn[1]  # seeded by epoch alone
    picks = np.asarray([i for b in drawn for x in b for i in x])
    share_a = (genres[picks] == "A").mean()
    assert 0.44 < share_a < 0.56, share_a  # uniform sampling would give 0.25

    cfg = tiny()
    cfg.sampling.genre_balance = 1.0
    straight = loop.train_stage("bps", cfg, data, "gb-a", tmp_path, max_steps=6, progress_bar=False)
    loop.train_stage("bps", cfg, data, "gb-b", tmp_path, max_steps=4, progress_bar=False)
    resumed = loop.train_stage("bps", tiny(), data, "gb-b", tmp_path, max_steps=2, progress_bar=False)
    a, b = loop.load_checkpoint(straight), loop.load_checkpoint(resumed)
    assert b["config"].sampling.genre_balance == 1.0  # the run's own config wins on resume
    for key, value in a["models"]["bps"].items():
        assert torch.allclose(value.float(), b["models"]["bps"][key].float(), atol=1e-6), key
    plain = loop.train_stage("bps", tiny(), data, "gb-c", tmp_path, max_steps=6, progress_bar=False)
    c = loop.load_checkpoint(plain)
    assert any(not torch.allclose(v.float(), c["models"]["bps"][k].float()) for k, v in a["models"]["bps"].items())


def test_key_frames_half_way_between_beats_for_bps_and_rps(dataset_root: Path) -> None:
    from danceanyway.train.data import with_key_frames

    data = load_dataset(dataset_root)
    keyed = with_key_frames(data, 2, 40)
    assert keyed.train.beat_frames.shape == (32, 40) and data.train.beat_frames.shape == (32, 20)
    for i in range(len(data.train)):
        beats = data.train.beat_frames[i, :data.train.beat_count[i]].tolist()
        keys = keyed.train.beat_frames[i, :keyed.train.beat_count[i]].tolist()
        assert set(beats) <= set(keys) and keys == sorted(keys)
        mids = [(a + b) // 2 for a, b in zip(beats, beats[1:]) if b - a >= 2]
        assert sorted(beats + mids) == keys
    # RPS is given a pose at every key frame (sparse_poses reads the keyed beat frames).
    _, m_beats = sparse_poses(data.train.take([0], torch.device("cpu")), 20, True)
    _, m_keys = sparse_poses(keyed.train.take([0], torch.device("cpu")), 20, True)
    assert m_keys.sum() > m_beats.sum()
    assert with_key_frames(data, 1, 20) is data
    with pytest.raises(ValueError, match="max_beats"):
        with_key_frames(data, 2, 20)


def _short_rps_run(args: list[str], run: Path, sets: list[str], steps: int):
    """Trains RPS `steps` steps with these --set overrides; its finite losses checked, the
    stage rebuilt from the checkpoint, and the dataset."""
    train_main(["--stage", "rps", *args, *[a for s in sets for a in ("--set", s)], "--max-steps", str(steps)])
    rows = _rows(run / "rps" / "train_losses.csv")
    assert len(rows) == steps and all(np.isfinite(float(r["rec"])) for r in rows)
    ckpt = loop.load_checkpoint(run / "rps" / "ckpt.pt")
    data = load_dataset(Path(args[args.index("--data") + 1]))
    return STAGE_TYPES["rps"](ckpt["config"], data), data


def test_rps_trained_on_bps_key_poses(dataset_root: Path, tmp_path: Path) -> None:
    """--set loss.rps_bps_keys=p: RPS's key poses come from the run's trained BPS in that share
    of the windows (unit bones, seed frames and the other windows untouched, the same under
    every draw of a window); without a trained BPS the run says what to do; val keeps the data's."""
    args = ["--config", "tiny", "--data", str(dataset_root), "--runs-dir", str(tmp_path), "--run-name", "bk",
            "--no-progress"]
    with pytest.raises(FileNotFoundError, match="train the bps stage"):
        train_main(["--stage", "rps", *args, "--set", "loss.rps_bps_keys=1.0", "--max-steps", "1"])
    train_main(["--stage", "bps", *args, "--max-steps", "3"])
    stage, data = _short_rps_run(args, tmp_path / "bk", ["loss.rps_bps_keys=1.0", "loss.rps_draws=2"], 3)
    stage.attach_bps(loop.load_checkpoint(tmp_path / "bk" / "bps" / "ckpt.pt"))
    w = data.train.take(list(range(8)), torch.device("cpu"))
    x_data, m_data = sparse_poses(w, stage.cfg.bps.seed_frames, True)
    x, m = stage._inputs(w, train=True)
    assert torch.equal(m, m_data)
    seed = stage.cfg.bps.seed_frames
    assert torch.equal(x[:, :seed], x_data[:, :seed])
    keyed = m[:, seed:] > 0
    assert keyed.any()
    new = x[:, seed:][keyed]
    assert not torch.allclose(new, x_data[:, seed:][keyed], atol=1e-3)  # BPS's, not the data's
    assert torch.allclose(new.norm(dim=-1), torch.ones(new.shape[:-1]), atol=1e-5)
    assert torch.equal(x[:, seed:][~keyed], x_data[:, seed:][~keyed])  # zeros where no key
    # Share 0.5: some windows keep the data's keys exactly, some get BPS's.
    stage.cfg.loss.rps_bps_keys = 0.5
    torch.manual_seed(1)
    x, _ = stage._inputs(data.train.take(list(range(32)), torch.device("cpu")), train=True)
    x_data, _ = sparse_poses(data.train.take(list(range(32)), torch.device("cpu")), seed, True)
    same = [torch.equal(x[i], x_data[i]) for i in range(32)]
    assert 4 < sum(same) < 28
    # Validation and evaluation give RPS the data's keys.
    assert torch.equal(stage._inputs(w, train=False)[0], sparse_poses(w, seed, True)[0])


def test_rps_key_thinning(dataset_root: Path, tmp_path: Path) -> None:
    """--set loss.rps_key_thin=p --set loss.rps_key_stride=k: in that share of the training
    windows only every k-th key pose after the seed stays in X and the mask (a random phase);
    the seed frames and the kept keys are the data's; validation gets every key."""
    args = ["--config", "tiny", "--data", str(dataset_root), "--runs-dir", str(tmp_path), "--run-name", "kt",
            "--no-progress"]
    stage, data = _short_rps_run(args, tmp_path / "kt", ["loss.rps_key_thin=1.0", "loss.rps_key_stride=2"], 2)
    seed = stage.cfg.bps.seed_frames
    w = data.train.take(list(range(32)), torch.device("cpu"))
    x_all, m_all = sparse_poses(w, seed, True)
    torch.manual_seed(0)
    x, m = stage._inputs(w, train=True)
    assert torch.equal(m[:, :seed], m_all[:, :seed]) and torch.equal(x[:, :seed], x_all[:, :seed])
    assert torch.all(m <= m_all)  # keys are only left out, never added
    kept = m[:, seed:] > 0
    assert torch.equal(x[:, seed:][kept], x_all[:, seed:][kept])
    assert torch.all(x[:, seed:][~kept] == 0)
    for i in range(32):
        given = torch.nonzero(m_all[i, seed:]).flatten()
        left = torch.nonzero(m[i, seed:]).flatten()
        if len(given) >= 2:  # every other key, from the first or the second
            assert torch.equal(left, given[0::2]) or torch.equal(left, given[1::2]), (given, left)
    # Share 0: nothing changes; validation gets every key whatever the share.
    assert torch.equal(stage._inputs(w, train=False)[1], m_all)
    stage.cfg.loss.rps_key_thin = 0.0
    assert torch.equal(stage._inputs(w, train=True)[1], m_all)


def test_bps_beat_discriminator(dataset_root: Path, tmp_path: Path) -> None:
    """--set loss.bps_adv_weight=w: BPS trains against a beat-pose discriminator (its logits
    one per window, masked over the real beats, the same whatever a window faces); the
    checkpoint carries it, the export takes BPS alone, and a resumed run continues it."""
    from danceanyway.nets import BeatDiscriminator
    args = ["--config", "tiny", "--data", str(dataset_root), "--runs-dir", str(tmp_path), "--run-name", "ba",
            "--no-progress"]
    train_main(["--stage", "bps", *args, "--set", "loss.bps_adv_weight=0.1", "--set", "loss.bps_draws=2",
                "--max-steps", "3"])
    rows = _rows(tmp_path / "ba" / "bps" / "train_losses.csv")
    assert len(rows) == 3 and all(np.isfinite(float(r["adv"])) and np.isfinite(float(r["d"])) for r in rows)
    ckpt = loop.load_checkpoint(tmp_path / "ba" / "bps" / "ckpt.pt")
    assert set(ckpt["models"]) == {"bps", "bps_disc"}
    train_main(["--stage", "bps", *args, "--max-steps", "2"])  # resumes with its discriminator: 2 more steps
    assert len(_rows(tmp_path / "ba" / "bps" / "train_losses.csv")) == 5
    data = load_dataset(dataset_root)
    disc = BeatDiscriminator(data.skeleton)
    disc.load_state_dict(loop.load_checkpoint(tmp_path / "ba" / "bps" / "ckpt.pt")["models"]["bps_disc"])
    w = data.train.take(list(range(4)), torch.device("cpu"))
    from danceanyway.train.data import beat_mask, beat_targets
    poses, mask = beat_targets(w), beat_mask(w)
    logit = disc(poses, mask)
    assert logit.shape == (4,)
    # Padded beat slots do not count; turning the whole window about the vertical changes nothing.
    padded = poses.clone()
    padded[mask == 0] = torch.randn_like(padded[mask == 0])
    assert torch.allclose(disc(padded, mask), logit, atol=1e-5)
    c, s = np.cos(0.7), np.sin(0.7)
    turn = torch.tensor([[c, 0, -s], [0, 1, 0], [s, 0, c]], dtype=poses.dtype)
    assert torch.allclose(disc(poses @ turn.T, mask), logit, atol=1e-4)
