"""Floor levelling (data/floor.py): a tilted, drifting capture floor is turned level and grounded."""
import numpy as np
import pytest

from danceanyway.data.floor import FOOT_JOINTS, FloorConfig, floor_stats, level_floor, lowest_foot_points, rotation_to_up
from danceanyway.data.skeleton import unit_bones
from data_synth import dancer_cm


def _walker(frames: int = 600, fps: float = 10.0) -> np.ndarray:
    """A dancer whose feet touch y = 0 at least once every 2 s (one foot lifts and falls)."""
    center, rel = dancer_cm(frames, fps)
    pos = (center[:, None] + rel) / 100.0
    pos[..., 1] -= lowest_foot_points(pos)[:, 1][:, None]  # feet on y = 0
    t = np.arange(frames) / fps
    lift = 0.06 * np.clip(np.sin(2 * np.pi * 0.7 * t), 0, None)  # a stepping foot, 6 cm up
    pos[:, list(FOOT_JOINTS[:3]), 1] += lift[:, None]
    return pos


def _tilt(pos: np.ndarray, degrees: float) -> np.ndarray:
    a = np.radians(degrees)
    rot = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    return pos @ rot.T


def test_rotation_to_up_takes_the_normal_to_up():
    n = np.array([0.1, 1.0, -0.2])
    np.testing.assert_allclose(rotation_to_up(n) @ (n / np.linalg.norm(n)), [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(rotation_to_up(np.array([0, 2.0, 0])), np.eye(3))


def test_a_tilted_drifting_floor_is_levelled_and_grounded():
    flat = _walker()
    t = np.arange(len(flat)) / 10.0
    bad = _tilt(flat, 4.0)
    bad[..., 1] += 0.15 * np.sin(2 * np.pi * t / 50.0)[:, None] + 0.3  # slow drift, 15 cm, and an offset
    fixed, fix = level_floor(bad, 10.0)
    # A drift that follows the dancer's path is partly indistinguishable from a tilt.
    assert fix.tilt_degrees == pytest.approx(4.0, abs=0.6)
    assert fix.before["tenSecondMeanRangeM"] > 0.1
    assert fix.after["tenSecondMeanRangeM"] < 0.02
    assert fix.after["contactSpreadM"] < 0.015 < fix.before["contactSpreadM"]
    assert fix.after["within3cm"] > 0.9
    np.testing.assert_allclose(np.linalg.norm(fixed[:, 8] - fixed[:, 7], axis=-1),
                               np.linalg.norm(bad[:, 8] - bad[:, 7], axis=-1), atol=1e-9)


def test_a_tilt_alone_is_turned_back_exactly():
    flat = _walker()
    fixed, fix = level_floor(_tilt(flat, 4.0) + np.array([0.0, 0.3, 0.0]), 10.0)
    assert fix.tilt_degrees == pytest.approx(4.0, abs=1e-6)
    # The body is turned, not bent: back to the flat capture's bones, its feet on y = 0.
    angle = np.degrees(np.arccos(np.clip((unit_bones(fixed) * unit_bones(flat)).sum(-1), -1, 1)))
    assert angle.max() < 1e-3
    np.testing.assert_allclose(lowest_foot_points(fixed)[:, 1], lowest_foot_points(flat)[:, 1], atol=0.01)


def test_a_level_floor_is_left_alone():
    flat = _walker()
    fixed, fix = level_floor(flat, 10.0)
    assert fix.tilt_degrees < 0.2
    np.testing.assert_allclose(fixed[..., 1], flat[..., 1], atol=0.01)
    assert floor_stats(fixed, 10.0)["within3cm"] == pytest.approx(floor_stats(flat, 10.0)["within3cm"], abs=0.02)


def test_the_option_off_keeps_the_capture():
    assert FloorConfig().level and not FloorConfig(level=False).level
