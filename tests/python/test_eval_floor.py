"""Feet and floor measures and the engine's grounding helpers (danceanyway.eval.floor)."""
import numpy as np
import pytest

from danceanyway.data.skeleton import JOINT_NAMES, ROOT_JOINT
from danceanyway.eval.floor import (FOOT_POINTS, JOIN_EASE_FRAMES, contact_weight, floor_report, floor_summary, ground_shifts,
                                    lowest_foot, rolling_floor, stance_corrections)
from eval_fixtures import rest_pose

FEET = [JOINT_NAMES.index(n) for n in FOOT_POINTS]


def standing(frames: int) -> np.ndarray:
    """(T, 23, 3): the rest pose with its lowest foot point on y = 0."""
    pose = rest_pose().copy()
    pose[:, 1] -= pose[FEET, 1].min()
    return np.repeat(pose[None], frames, axis=0)


def test_a_dancer_standing_on_the_floor_is_near_it_without_drift_or_sliding():
    report = floor_report(standing(250))
    assert report.near_floor_share == 1.0
    assert report.block_means_m == [0.0, 0.0]  # two whole 10 s blocks of 25 s
    assert report.sliding_mps == 0.0 and report.contact_sliding_mps == 0.0
    assert report.contact_share > 0


def test_a_sinking_dancer_drifts_and_a_gliding_one_slides():
    sinking = standing(300)
    sinking[..., 1] -= np.linspace(0.0, 0.6, 300)[:, None]  # 2 cm/s down
    report = floor_report(sinking)
    assert report.worst_block_mean_m == pytest.approx(-0.5, abs=0.01)  # the third block, 20–30 s
    assert report.near_floor_share == pytest.approx(16 / 300, abs=0.01)  # the first 1.5 s within 3 cm
    gliding = standing(100)
    gliding[..., 0] += 0.02 * np.arange(100)[:, None]  # 0.2 m/s across the floor
    glide = floor_report(gliding)
    assert glide.sliding_mps == pytest.approx(0.2) and glide.contact_sliding_mps == pytest.approx(0.2)
    gliding[..., 0] *= 2  # 0.4 m/s: on the floor but not planted
    assert floor_report(gliding).sliding_mps == pytest.approx(0.4)
    assert np.isnan(floor_report(gliding).contact_sliding_mps)


def test_rolling_floor_follows_a_drifting_capture_floor():
    motion = standing(400)
    drift = np.linspace(0.0, 0.3, 400)
    motion[..., 1] += drift[:, None]
    floor = rolling_floor(lowest_foot(motion))
    np.testing.assert_allclose(floor[20:-20], drift[20:-20], atol=0.01)
    assert floor_report(motion, floor_y=floor).near_floor_share == 1.0
    assert floor_report(motion).near_floor_share < 0.2


def test_contact_weight_ramps_from_planted_to_free():
    assert contact_weight(np.float64(0.0), np.float64(0.0)) == 1.0
    assert contact_weight(np.float64(0.0225), np.float64(0.0)) == pytest.approx(0.5)
    assert contact_weight(np.float64(0.0), np.float64(0.225)) == pytest.approx(0.5)
    assert contact_weight(np.float64(0.031), np.float64(0.0)) == 0.0
    assert contact_weight(np.float64(0.0), np.float64(0.31)) == 0.0


def test_stance_corrections_hold_a_planted_foot_and_leave_a_stepping_one():
    motion = standing(11)
    step = np.zeros((10, 2))
    step[:, 0] = 0.01  # the network moves the root 0.1 m/s while the feet stay in the pose: skating
    held = stance_corrections(motion, step, ROOT_JOINT)
    np.testing.assert_allclose(held, -step)  # every planted point would slide by the root step
    lifted = motion.copy()
    lifted[:, FEET, 1] += 0.2  # both feet in the air: nothing to hold
    np.testing.assert_allclose(stance_corrections(lifted, step, ROOT_JOINT), 0.0)


def test_ground_shifts_put_the_lowest_foot_on_the_floor_easing_a_join_in():
    lowest = np.array([0.06, 0.05, 0.07, 0.06, 0.05, 0.06, 0.04, -0.02])
    np.testing.assert_allclose(ground_shifts(lowest, ease_join=False), -lowest)
    eased = lowest + ground_shifts(lowest, ease_join=True)  # heights after the shift
    w = 1 - (np.arange(JOIN_EASE_FRAMES) + 1) / (JOIN_EASE_FRAMES + 1)
    np.testing.assert_allclose(eased[:JOIN_EASE_FRAMES], 0.06 * w)
    np.testing.assert_allclose(eased[JOIN_EASE_FRAMES:], 0.0)


def test_floor_summary_pools_songs_and_names_every_variant():
    on_floor = [standing(120), standing(200)]
    sinking = standing(200)
    sinking[..., 1] -= np.linspace(0.0, 0.4, 200)[:, None]
    summary = floor_summary(on_floor, {"full": on_floor, "sinking": [standing(120), sinking]})
    assert summary["groundTruth"]["nearFloorShare"] == 1.0 and summary["models"]["full"]["worstBlockMeanM"] == 0.0
    sunk = summary["models"]["sinking"]
    assert sunk["worstBlockMeanM"] < -0.2 and 0.3 < sunk["nearFloorShare"] < 0.5  # pooled over 320 frames
    assert set(summary["goal"]) == {"nearFloorShare", "worstBlockMeanM", "contactSlidingMps"}


def test_feet_folded_into_a_stick_are_out_of_the_capture_shape_and_stand_tall():
    from danceanyway.eval.floor import foot_shape_measures

    pos = standing(20)
    a, h, t = (JOINT_NAMES.index(f"left_{n}") for n in ("ankle", "heel", "toe"))
    inside, above = foot_shape_measures(pos, (0.0, 180.0))
    assert inside.all()
    # Fold the left foot: heel straight below the ankle, toe straight below the heel.
    folded = pos.copy()
    folded[:, h] = folded[:, a] - np.array([0.0, 0.1, 0.0])
    folded[:, t] = folded[:, h] - np.array([0.0, 0.2, 0.0])
    inside, above = foot_shape_measures(folded, (100.0, 150.0))
    assert not inside[:20].any()  # the left foot's frames come first
    assert above[:20] == pytest.approx(0.3)
    summary = floor_summary([pos], {"full": [folded]}, foot_angle_deg=(100.0, 150.0))
    assert summary["models"]["full"]["footShapeShare"] <= 0.5
