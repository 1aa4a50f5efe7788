"""eval/where_lost.py: where the motion's speed is lost (tiny real ONNX graphs, eval_fixtures)."""
import numpy as np

from danceanyway.eval.generate import DanceModel
from danceanyway.eval.sequences import Sequence
from danceanyway.eval.where_lost import joint_speed, song_report
from eval_fixtures import write_tiny_export


def test_joint_speed_is_root_relative():
    rng = np.random.default_rng(0)
    pos = rng.normal(size=(30, 23, 3))
    travelled = pos + np.linspace(0, 3, 30)[:, None, None] * np.array([1.0, 0.0, 0.5])
    np.testing.assert_allclose(joint_speed(travelled), joint_speed(pos), atol=1e-12)
    doubled = pos.copy()
    doubled[1:] = pos[:1] + 2 * (pos[1:] - pos[:1])
    assert joint_speed(doubled)[0] == 2 * joint_speed(pos)[0] > 0


def test_a_dance_measured_against_itself_loses_nothing(tmp_path):
    """The model's own free dance as the data: every window seeded with its own frames
    makes those same frames again (same noise stream), so both ratios are 1; a song that
    moves twice as fast as the model reads about half."""
    model = DanceModel(write_tiny_export(tmp_path / "export"))
    rng = np.random.default_rng(1)
    audio, beats = rng.normal(size=(230, 73)).astype(np.float32), np.arange(3, 230, 7)
    own = model.generate(audio, beats, noise_seed=0)
    same = Sequence("SELF", own.poses, own.root, audio, beats)
    report = song_report(model, [same], noise_seed=0)
    assert abs(report["songs"]["SELF"]["free"] - 1) < 1e-5 and abs(report["songs"]["SELF"]["gtSeeded"] - 1) < 1e-4
    # Twice the motion per frame: each frame's bones turned twice as far from the first frame's.
    first = own.poses[:1]
    fast = own.poses + (own.poses - first)
    fast /= np.linalg.norm(fast, axis=-1, keepdims=True)
    quick = song_report(model, [Sequence("FAST", fast.astype(np.float32), own.root, audio, beats)], noise_seed=0)
    assert 0.3 < quick["all"]["free"] < 0.8, quick


def test_checkpoint_report_per_genre(tmp_path):
    """From tiny trained checkpoints: the pooled rows and one set per genre of the val windows."""
    import torch

    from danceanyway.eval.where_lost import checkpoint_report
    from danceanyway.train import loop
    from danceanyway.train.configs import tiny
    from danceanyway.train.data import load_dataset
    from danceanyway.train.synthetic import write_synthetic_dataset

    torch.set_num_threads(1)
    root = write_synthetic_dataset(tmp_path / "data", {"train": 32, "val": 8, "test": 4})
    data = load_dataset(root)
    for stage in ("bps", "rps", "traj"):
        loop.train_stage(stage, tiny(), data, "wl", tmp_path / "runs", max_steps=2, progress_bar=False)
    report = checkpoint_report(tmp_path / "runs", "wl", "wl", "wl", root)
    assert report["windows"] == 8 and sorted(report["byGenre"]) == ["A", "B"]
    assert [report["byGenre"][g]["windows"] for g in ("A", "B")] == [4, 4]  # val sequence 0 is "A", 1 is "B"
    for part in (report, *report["byGenre"].values()):
        assert part["truthMps"] > 0 and np.isfinite(part["rpsTrueBeats"]["jointSpeed"])
        assert np.isfinite(part["bpsBeatChange"]["ratio"]) and np.isfinite(part["trajFromTruePoses"]["rootSpeed"])
    # The pooled data speed lies between the genres' (both have four windows of equal length).
    a, b = report["byGenre"]["A"]["truthMps"], report["byGenre"]["B"]["truthMps"]
    assert abs(report["truthMps"] - (a + b) / 2) < 1e-5
