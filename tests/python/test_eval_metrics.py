"""FID, diversity, BAS and PFC on cases whose answers are known."""
import numpy as np
import pytest

from danceanyway.data.skeleton import JOINT_NAMES
from danceanyway.eval.metrics import (
    BeatConfig, average_pairwise_distance, beat_align_score, beat_alignment, diversity, fid,
    frechet_distance, motion_beats, physical_foot_contact,
)

J = len(JOINT_NAMES)


def features(n: int, d: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).normal(size=(n, d))


def test_identical_sets_give_fid_zero():
    x = features(200, 8, 0)
    assert fid(x, x.copy()) == pytest.approx(0.0, abs=1e-6)


def test_fid_grows_with_a_mean_shift_as_d_times_shift_squared():
    reference = features(4000, 6, 1)
    values = []
    for shift in (0.0, 0.5, 1.0, 2.0):
        values.append(fid(features(4000, 6, 2) + shift, reference))
    assert values == sorted(values)
    # equal covariances: FID ≈ |Δμ|² = D · shift² in reference-std units
    assert values[3] == pytest.approx(6 * 4.0, rel=0.05)
    assert values[0] < 0.05


def test_fid_sees_a_change_of_spread():
    reference = features(3000, 4, 3)
    assert fid(reference * 2.0, reference) == pytest.approx(4 * (2.0 - 1.0) ** 2, rel=0.05)


def test_frechet_distance_rejects_a_single_sample():
    with pytest.raises(ValueError, match="at least two"):
        frechet_distance(np.zeros((1, 3)), np.zeros((5, 3)))


def test_diversity_of_identical_samples_is_zero():
    reference = features(50, 5, 4)
    same = np.repeat(features(1, 5, 5), 10, axis=0)
    assert diversity(same, reference) == pytest.approx(0.0, abs=1e-12)


def test_average_pairwise_distance_of_a_known_triangle():
    triangle = np.array([[0.0, 0.0], [3.0, 0.0], [0.0, 4.0]])
    assert average_pairwise_distance(triangle) == pytest.approx((3 + 4 + 5) / 3)


def test_diversity_is_measured_in_reference_std_units():
    reference = np.array([[0.0], [2.0]])  # std 1
    assert diversity(np.array([[0.0], [3.0]]), reference) == pytest.approx(3.0)


def periodic_dance(frames: int, period: int, phase: int) -> np.ndarray:
    """All joints sway along X with a speed whose minima fall on frames phase + n·period."""
    k = np.arange(frames - 1)
    speed = 1.05 - np.cos(2 * np.pi * (k - phase) / period)  # metres per frame / 10, min at the beats
    x = np.concatenate([[0.0], np.cumsum(0.01 * speed)])
    motion = np.zeros((frames, J, 3))
    motion[..., 0] = x[:, None]
    motion[..., 1] = np.linspace(0, 1.6, J)[None, :]
    return motion


def test_bas_config_converts_the_60fps_sigmas_to_our_grid():
    cfg = BeatConfig(fps=10.0)
    assert cfg.align_sigma_frames == pytest.approx(0.5)
    assert cfg.smoothing_sigma_frames == pytest.approx(5 / 6)


def test_speed_minima_exactly_on_the_beats_give_bas_one():
    motion = periodic_dance(120, period=6, phase=3)
    beats = np.arange(3, 118, 6)  # interior speed minima (the speed has 119 samples)
    np.testing.assert_array_equal(motion_beats(motion), beats)
    assert beat_align_score(motion, beats) == pytest.approx(1.0)


def test_one_frame_off_scores_exp_minus_two():
    # σ = 0.5 frames: d = 1 frame gives exp(−1 / (2 · 0.25))
    assert beat_alignment(np.array([10, 20]), np.array([11, 20]), 0.5) == pytest.approx((np.exp(-2) + 1) / 2)


def test_shuffling_music_against_motion_lowers_bas():
    songs = [(6, 3), (7, 1), (5, 2)]  # (period, phase) in frames: 100, 86 and 120 bpm
    dances = [periodic_dance(150, p, ph) for p, ph in songs]
    beats = [np.arange(ph, 148, p) for p, ph in songs]  # beats on interior speed samples
    matched = np.mean([beat_align_score(d, b) for d, b in zip(dances, beats)])
    shuffled = np.mean([beat_align_score(d, beats[(i + 1) % 3]) for i, d in enumerate(dances)])
    assert matched == pytest.approx(1.0) and shuffled < 0.6


def test_still_motion_has_no_motion_beats_and_bas_zero():
    still = np.zeros((50, J, 3))
    assert motion_beats(still).size == 0
    assert beat_align_score(still, np.array([5, 15, 25])) == 0.0


def test_bas_ignores_beats_past_the_motion_and_needs_a_beat():
    motion = periodic_dance(60, period=6, phase=3)
    assert beat_align_score(motion, np.array([9, 15, 500])) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="at least one music beat"):
        beat_align_score(motion, np.array([500]))


def pose_with_feet(frames: int) -> np.ndarray:
    motion = np.zeros((frames, J, 3))
    motion[:, :, 1] = 1.0
    for name in ("left_ankle", "left_toe", "right_ankle", "right_toe"):
        motion[:, JOINT_NAMES.index(name), 1] = 0.05
    return motion


def test_pfc_is_zero_for_a_still_pose_and_for_planted_feet():
    still = pose_with_feet(30)
    assert physical_foot_contact(still) == 0.0
    swaying = still.copy()
    root = JOINT_NAMES.index("spine")
    swaying[:, root, 0] = 0.1 * np.sin(np.arange(30) / 2.0)  # the root accelerates, the feet stay put
    assert physical_foot_contact(swaying) == 0.0


def test_pfc_penalizes_sliding_feet_under_an_accelerating_root():
    frames = 40
    t = np.arange(frames) / 10.0
    sliding = pose_with_feet(frames)
    sliding[:, :, 0] += (0.5 * t**2)[:, None]  # everything, feet included, accelerates at 1 m/s²
    value = physical_foot_contact(sliding)
    # root_a normalized to 1; each foot moves t·dt + dt²/2 per frame → (× 10/30) per EDGE frame
    step = (t[2:] - t[1:-1]) * (0.5 * (t[2:] + t[1:-1]))
    expected = np.mean((step / 3.0) ** 2) * 1e4
    assert value == pytest.approx(expected, rel=1e-6)
