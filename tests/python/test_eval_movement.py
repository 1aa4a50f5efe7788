"""Known answers of the movement measures (eval/movement.py) on synthetic motion."""
import numpy as np
import pytest

from danceanyway.data.skeleton import ROOT_JOINT
from danceanyway.eval.features import joint_index
from danceanyway.eval.movement import (
    CORE_MEASURES, JOINT_GROUPS, FrameSeries, MovementGoals, compare, genre_of, knee_bend, measures,
)
from test_eval_features import standing_pose

FPS = 10.0


def spinning(frames: int, omega_rad_s: float, travel_m_s: float = 0.0) -> np.ndarray:
    """The standing pose turning about the vertical through its root at ω, the root moving along x."""
    pose = standing_pose()
    root = pose[ROOT_JOINT]
    angle = omega_rad_s * np.arange(frames) / FPS
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    rel = pose - root
    out = np.repeat(pose[None], frames, axis=0)
    out[..., 0] = root[0] + c * rel[:, 0] + s * rel[:, 2]
    out[..., 2] = root[2] - s * rel[:, 0] + c * rel[:, 2]
    out[..., 0] += travel_m_s * np.arange(frames)[:, None] / FPS
    return out


def horizontal_radii() -> np.ndarray:
    rel = standing_pose() - standing_pose()[ROOT_JOINT]
    return np.delete(np.hypot(rel[:, 0], rel[:, 2]), ROOT_JOINT)


def test_turning_on_the_spot_has_the_chord_speed_and_acceleration_and_no_root_speed():
    omega, dt = 2.0, 1.0 / FPS
    m = measures(FrameSeries.of(spinning(50, omega), FPS))
    r = horizontal_radii()
    assert m["jointSpeed"] == pytest.approx(np.mean(2 * r * np.sin(omega * dt / 2)) / dt, rel=1e-9)
    assert m["acceleration"] == pytest.approx(np.mean(2 * r * (1 - np.cos(omega * dt))) / dt**2, rel=1e-9)
    assert m["rootSpeed"] == pytest.approx(0.0, abs=1e-12)
    assert m["kneeRange"] == pytest.approx(0.0, abs=1e-12)  # a rigid turn does not bend the knees


def test_travel_is_root_speed_and_not_joint_speed():
    still = measures(FrameSeries.of(spinning(40, 1.0), FPS))
    moving = measures(FrameSeries.of(spinning(40, 1.0, travel_m_s=0.6), FPS))
    assert moving["rootSpeed"] == pytest.approx(0.6, rel=1e-9)
    assert moving["jointSpeed"] == pytest.approx(still["jointSpeed"], rel=1e-9)
    assert moving["acceleration"] == pytest.approx(still["acceleration"], rel=1e-9)


def bending(frames: int, low_rad: float, high_rad: float) -> np.ndarray:
    """Both shins swing forward about the knees: `low` bend in the first half of the frames, `high` after."""
    pose = np.repeat(standing_pose()[None], frames, axis=0)
    angle = np.where(np.arange(frames) < frames // 2, low_rad, high_rad)
    for side in ("left", "right"):
        hip, knee = pose[0, joint_index(f"{side}_hip")], joint_index(f"{side}_knee")
        pose[:, knee] = hip + np.array([0.0, -0.45, 0.0])
        for joint in ("ankle", "heel", "toe"):
            rel = standing_pose()[joint_index(f"{side}_{joint}")] - standing_pose()[joint_index(f"{side}_ankle")]
            # the shin (0, −0.4, 0) turned by the angle about x: (0, −0.4 cos, 0.4 sin)
            ankle = pose[:, knee] + np.stack([np.zeros(frames), -0.4 * np.cos(angle), 0.4 * np.sin(angle)], axis=1)
            pose[:, joint_index(f"{side}_{joint}")] = ankle + (rel if joint != "ankle" else 0.0)
    return pose


def test_knee_bend_is_one_minus_the_cosine_and_its_range_the_percentile_spread():
    motion = bending(40, 0.2, 1.0)
    bend = knee_bend(motion)
    assert bend.shape == (40, 2)
    assert bend[0] == pytest.approx([1 - np.cos(0.2)] * 2) and bend[-1] == pytest.approx([1 - np.cos(1.0)] * 2)
    m = measures(FrameSeries.of(motion, FPS))
    assert m["kneeBendLow"] == pytest.approx(1 - np.cos(0.2))
    assert m["kneeBendHigh"] == pytest.approx(1 - np.cos(1.0))
    assert m["kneeRange"] == pytest.approx(np.cos(0.2) - np.cos(1.0))


def test_group_speeds_come_from_their_own_joints():
    motion = np.repeat(standing_pose()[None], 30, axis=0)
    t = np.arange(30) / FPS
    for name in JOINT_GROUPS["head"]:  # only the head nods, at 0.3 m/s
        motion[:, joint_index(name), 2] += 0.3 * t
    m = measures(FrameSeries.of(motion, FPS))
    assert m["head"] == pytest.approx(0.3)
    assert m["knees"] == m["arms"] == m["feet"] == 0.0
    assert m["jointSpeed"] == pytest.approx(0.3 * 2 / 22)


def test_genre_comes_from_the_dance_with_melody_name_or_the_sequence():
    assert genre_of("DANCE_C_2") == "cha-cha" and genre_of("DANCE_R_10") == "rumba"
    assert genre_of("DANCE_T_1") == "tango" and genre_of("DANCE_W_31") == "waltz"
    assert genre_of("gBR_sBM_cAll_d04_mBR0_ch01", "break") == "break"
    assert genre_of("anything") == "all"


def shrunk(motion: np.ndarray, factor: float) -> np.ndarray:
    root = motion[:, ROOT_JOINT : ROOT_JOINT + 1]
    return root + factor * (motion - root)


def test_half_the_movement_fails_speed_and_keeps_knee_range_root_and_acceleration_passes():
    truth = [spinning(60, 1.5, 0.4), bending(60, 0.1, 0.9)]
    truth[1][:, :, 0] += 0.05 * np.arange(60)[:, None]  # travels 0.5 m/s
    generated = [shrunk(m, 0.5) for m in truth]
    rows = compare(["DANCE_W_1", "DANCE_C_3"], ["waltz", "cha-cha"], truth, generated)
    assert [r["genre"] for r in rows] == ["cha-cha", "waltz", "all"]
    waltz = rows[1]
    assert waltz["songs"] == ["DANCE_W_1"] and waltz["seconds"] == 6.0
    assert waltz["ratios"]["jointSpeed"] == pytest.approx(0.5)
    assert waltz["ratios"]["acceleration"] == pytest.approx(0.5)
    assert waltz["ratios"]["rootSpeed"] == pytest.approx(1.0)
    assert not waltz["pass"]["jointSpeed"] and waltz["pass"]["acceleration"] and waltz["pass"]["rootSpeed"]
    chacha = rows[0]
    assert chacha["ratios"]["kneeRange"] == pytest.approx(1.0)  # shrinking keeps the angles
    assert chacha["pass"]["kneeRange"] and not chacha["corePass"]
    assert not any(rows[2]["pass"][g] for g in ("knees", "ankles", "feet"))


def test_the_same_motion_passes_and_jitter_fails_the_acceleration_goal():
    truth = [bending(60, 0.1, 0.9)]
    truth[0][:, :, 0] += 0.04 * np.arange(60)[:, None]  # travels 0.4 m/s
    same = compare(["DANCE_R_1"], ["rumba"], truth, [truth[0].copy()])
    assert [r["genre"] for r in same] == ["rumba"]
    assert same[0]["corePass"] and all(same[0]["ratios"][m] == pytest.approx(1.0) for m in CORE_MEASURES)
    jitter = truth[0].copy()
    sign = np.where(np.arange(60) % 2 == 0, 1.0, -1.0)[:, None]
    jitter[:, [j for j in range(23) if j != ROOT_JOINT], 1] += 0.02 * sign  # 2 cm up/down every frame
    row = compare(["DANCE_R_1"], ["rumba"], truth, [jitter])[0]
    assert row["ratios"]["acceleration"] > MovementGoals().accel_max and not row["pass"]["acceleration"]


def test_slow_travel_fails_the_root_goal():
    truth = [spinning(40, 1.0, 0.8)]
    slow = [spinning(40, 1.0, 0.4)]
    row = compare(["DANCE_T_1"], ["tango"], truth, slow)[0]
    assert row["ratios"]["rootSpeed"] == pytest.approx(0.5) and not row["pass"]["rootSpeed"]
    assert row["pass"]["jointSpeed"]


def test_mismatched_inputs_are_refused():
    with pytest.raises(ValueError, match="same non-zero number"):
        compare(["a"], ["waltz"], [spinning(10, 1.0)], [])
    with pytest.raises(ValueError, match=r"\(T >= 3, 23, 3\)"):
        FrameSeries.of(np.zeros((2, 23, 3)))
