"""Resampling with a low-pass, time stretching and root displacement."""
import numpy as np

from danceanyway.data.motion import rate_ratio, resample_motion, root_displacement, stretch_time


def test_rate_ratios():
    assert rate_ratio(25, 10) == (2, 5)
    assert rate_ratio(60, 10) == (1, 6)


def test_25_to_10_fps_keeps_slow_motion_and_removes_aliasing():
    t25 = np.arange(500) / 25
    slow = np.sin(2 * np.pi * 1.0 * t25)
    fast = 0.5 * np.sin(2 * np.pi * 9.0 * t25)  # above the 5 Hz Nyquist of 10 fps
    x = (slow + fast)[:, None, None] * np.ones((1, 2, 3))
    y = resample_motion(x, 25, 10)
    assert y.shape == (200, 2, 3)
    t10 = np.arange(200) / 10
    inner = slice(10, 190)
    err = np.abs(y[inner, 0, 0] - np.sin(2 * np.pi * t10[inner])).max()
    dropped = (slow + fast)[np.round(t10 * 25).astype(int)]  # every 2.5th frame, rounded
    drop_err = np.abs(dropped[inner] - np.sin(2 * np.pi * t10[inner])).max()
    assert err < 0.05 < 0.3 < drop_err  # frame dropping aliases 9 Hz to 1 Hz; the filter removes it


def test_resampling_keeps_a_drifting_path_at_the_ends():
    t = np.arange(250) / 25
    path = np.stack([2.0 + 0.7 * t, np.ones_like(t), -t], axis=1)[:, None, :]
    y = resample_motion(path, 25, 10)[:, 0]
    expected = np.stack([2.0 + 0.7 * np.arange(100) / 10, np.ones(100), -np.arange(100) / 10], axis=1)
    np.testing.assert_allclose(y, expected, atol=1e-3)


def test_stretch_time_plays_faster_with_fewer_frames():
    t = np.arange(400) / 10
    x = np.sin(2 * np.pi * 0.25 * t)[:, None]
    y = stretch_time(x, 1.05)
    assert abs(len(y) - 400 / 1.05) <= 1
    t_new = np.arange(len(y)) / 10
    inner = slice(10, len(y) - 10)
    np.testing.assert_allclose(y[inner, 0], np.sin(2 * np.pi * 0.25 * 1.05 * t_new[inner]), atol=0.02)


def test_root_displacement_starts_at_zero_and_sums_back():
    root = np.cumsum(np.random.default_rng(0).normal(size=(30, 3)), axis=0)
    disp = root_displacement(root)
    assert (disp[0] == 0).all()
    np.testing.assert_allclose(root[0] + np.cumsum(disp, axis=0), root)
