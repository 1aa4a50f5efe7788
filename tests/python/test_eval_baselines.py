"""Baselines and dataset loading for the evaluation table."""
import json

import numpy as np
import pytest

from danceanyway.data.skeleton import unit_bones
from danceanyway.eval.baselines import mean_pose, random_training_clips, still_mean_pose, wrong_song_beats
from danceanyway.eval.sequences import Sequence, open_dataset
from eval_fixtures import rest_pose, write_tiny_dataset


def sequence(name: str, frames: int, beats: np.ndarray, x_speed: float = 0.0) -> Sequence:
    pose = unit_bones(rest_pose()[None])[0]
    root = np.zeros((frames, 3))
    root[:, 0] = x_speed * np.arange(frames)
    root[:, 1] = 1.0
    return Sequence(name, np.repeat(pose[None], frames, axis=0), root, np.zeros((frames, 73)), beats)


LENGTHS = np.linalg.norm(np.diff(rest_pose()[[2, 3]], axis=0), axis=-1).repeat(22)


def test_wrong_song_pairs_each_motion_with_the_next_song_cut_to_it():
    test = [sequence("a", 50, np.array([1, 11, 21])), sequence("b", 15, np.array([4, 9, 14])),
            sequence("c", 40, np.array([2, 30]))]
    beats = wrong_song_beats(test)
    np.testing.assert_array_equal(beats[0], [4, 9, 14])
    np.testing.assert_array_equal(beats[1], [2])  # song c's beats inside b's 15 frames
    np.testing.assert_array_equal(beats[2], [1, 11, 21])


def test_single_test_song_is_shifted_by_half_a_beat():
    np.testing.assert_array_equal(wrong_song_beats([sequence("a", 40, np.array([0, 10, 20, 30]))])[0], [5, 15, 25, 35])


def test_random_clips_fill_the_length_and_continue_the_root_on_the_floor():
    train = [sequence("t0", 30, np.array([]), x_speed=0.1), sequence("t1", 25, np.array([]), x_speed=0.1)]
    (motion,) = random_training_clips([47], train, LENGTHS, clip_frames=20, rng=np.random.default_rng(0))
    assert motion.shape == (47, 23, 3)
    root = motion[:, 2]
    np.testing.assert_allclose(np.diff(root[:, 0])[:19], 0.1, atol=1e-9)
    assert np.all(np.abs(np.diff(root[:, 0])) <= 0.1 + 1e-9)  # no jump where clips meet
    np.testing.assert_allclose(root[:, 1], 1.0)
    with pytest.raises(ValueError, match="no training sequence has 99 frames"):
        random_training_clips([10], train, LENGTHS, clip_frames=99, rng=np.random.default_rng(0))


def test_still_mean_pose_is_still():
    train = [sequence("t0", 30, np.array([]))]
    (motion,) = still_mean_pose([12], train, LENGTHS)
    assert motion.shape == (12, 23, 3) and np.all(motion == motion[0])
    np.testing.assert_allclose(np.linalg.norm(mean_pose(train), axis=-1), 1.0)


def test_dataset_splits_and_sequences_load(tmp_path):
    dataset = open_dataset(write_tiny_dataset(tmp_path / "d"))
    assert dataset.names("test") == ["te0", "te1", "te2"]
    seq = dataset.load("te1")
    assert seq.poses.shape == (170, 22, 3) and seq.audio.shape == (170, 73) and seq.beat_frames.max() < 170
    with pytest.raises(ValueError, match="no split 'holdout'"):
        dataset.names("holdout")
    (tmp_path / "d" / "sequences" / "te2.npz").unlink()
    with pytest.raises(FileNotFoundError, match="te2.npz"):
        dataset.load("te2")


def test_dataset_with_extra_split_fields_and_bad_lengths(tmp_path):
    root = write_tiny_dataset(tmp_path / "d")
    splits = json.loads((root / "splits.json").read_text())
    (root / "splits.json").write_text(json.dumps({**splits, "rule": "text", "genres": {"te0": "W"}}))
    assert sorted(open_dataset(root).splits) == ["test", "train", "val"]
    (root / "skeleton.json").write_text(json.dumps({"boneLengths": [0.1, 0.2]}))
    with pytest.raises(ValueError, match=r"boneLengths has \(2,\)"):
        open_dataset(root)
