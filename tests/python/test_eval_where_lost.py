"""eval/where_lost.py: where the motion's speed is lost (tiny real ONNX graphs, eval_fixtures)."""
import numpy as np

from danceanyway.eval.generate import DanceModel
from danceanyway.eval.sequences import Sequence
from danceanyway.eval.where_lost import interpolate_keys, joint_speed, song_report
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
        ceiling = part["interpolatedTrueKeys"]
        # Interpolating keys smooths what lies between them; more keys keep more of it.
        assert 0 < ceiling["beats"] <= ceiling["halfBeats"] + 1e-3 and ceiling["halfBeats"] <= 1 + 1e-3, ceiling
    # The pooled data speed lies between the genres' (both have four windows of equal length).
    a, b = report["byGenre"]["A"]["truthMps"], report["byGenre"]["B"]["truthMps"]
    assert abs(report["truthMps"] - (a + b) / 2) < 1e-5


def test_interpolating_key_poses():
    """Key frames and frames outside their span keep their poses; between two keys each bone
    is the normalized blend of theirs, half-way at the middle; every frame a key changes nothing."""
    rng = np.random.default_rng(3)
    poses = rng.normal(size=(12, 4, 3))
    poses /= np.linalg.norm(poses, axis=-1, keepdims=True)
    out = interpolate_keys(poses, np.array([2, 6, 9]))
    for t in (0, 1, 2, 6, 9, 10, 11):
        np.testing.assert_array_equal(out[t], poses[t])
    np.testing.assert_allclose(np.linalg.norm(out, axis=-1), 1, atol=1e-12)
    mid = poses[2] + poses[6]
    np.testing.assert_allclose(out[4], mid / np.linalg.norm(mid, axis=-1, keepdims=True), atol=1e-12)
    np.testing.assert_array_equal(interpolate_keys(poses, np.arange(12)), poses)


def test_interpolation_ratio_is_one_with_every_frame_a_key(tmp_path):
    """The ceiling's ratio: 1 when every frame is a key, below 1 with three keys."""
    from danceanyway.eval.where_lost import _Probe
    from danceanyway.train import motion_losses as M
    from danceanyway.train.data import load_dataset
    from danceanyway.train.synthetic import write_synthetic_dataset

    data = load_dataset(write_synthetic_dataset(tmp_path, {"train": 4, "val": 4, "test": 1}))
    probe = _Probe(M.Kinematics(data.skeleton), 20, [0])
    poses = data.val.poses[:3]
    every = [np.arange(poses.shape[1])] * 3
    assert abs(probe.interpolation_ratio(poses, every) - 1) < 1e-6
    sparse = [np.array([20, 45, 69])] * 3
    assert probe.interpolation_ratio(poses, sparse) < 1
