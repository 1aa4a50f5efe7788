"""The model card's figures (eval/figures.py): what they draw and that real PNGs come out."""
import numpy as np
import pytest

from danceanyway.data.skeleton import ROOT_JOINT
from danceanyway.eval.features import joint_index
from danceanyway.eval.figures import FigureConfig, pick_songs, side_view, sheet_frames, speed_series, write_figures
from eval_fixtures import swaying_positions
from test_eval_features import standing_pose

plt = pytest.importorskip("matplotlib.pyplot")


def test_side_view_looks_along_the_facing_direction():
    pose = standing_pose()  # faces +Z
    turned = pose.copy()
    turned[:, [0, 2]] = pose[:, [2, 0]] * [1, -1]  # (x, z) → (z, −x): a quarter turn, now facing +X
    for motion in (pose, turned):
        view = side_view(np.repeat(motion[None], 3, axis=0))
        assert view.shape == (3, 23, 2)
        assert view[0, joint_index("left_toe"), 0] == pytest.approx(0.15)  # 15 cm ahead of the root
        assert view[0, joint_index("left_heel"), 0] == pytest.approx(-0.05)
        assert view[0, :, 1] == pytest.approx(motion[:, 1])  # heights are world heights
        assert view[0, ROOT_JOINT, 0] == 0.0


def test_sheet_frames_every_half_second_from_the_start_time_or_zero():
    cfg = FigureConfig()
    assert sheet_frames(400, cfg).tolist() == [200, 205, 210, 215, 220, 225, 230, 235, 240]
    assert sheet_frames(100, cfg).tolist() == [0, 5, 10, 15, 20, 25, 30, 35, 40]  # too short for 20 s + 4 s
    assert sheet_frames(12, cfg).tolist() == [0, 5, 10]


def test_one_song_per_genre_known_genres_first():
    genres = ["waltz", "cha-cha", "waltz", "salsa", "rumba"]
    assert pick_songs([f"s{i}" for i in range(5)], genres, 4) == [1, 4, 0, 3]
    assert pick_songs([f"s{i}" for i in range(5)], genres, 2) == [1, 4]


def test_speed_series_of_a_still_pose_is_zero_and_of_a_swaying_one_is_not():
    cfg = FigureConfig()
    still = np.repeat(standing_pose()[None], 50, axis=0)
    sway = swaying_positions(50, 6, 0, 0.0, np.random.default_rng(0))
    joints = [j for j in range(23) if j != ROOT_JOINT]
    assert speed_series(still, joints, cfg).shape == (49,) and not speed_series(still, joints, cfg).any()
    assert speed_series(sway, joints, cfg).min() > 0


def test_write_figures_makes_one_sheet_per_genre_and_the_speed_plot(tmp_path):
    rng = np.random.default_rng(1)
    truth = [swaying_positions(300, 6, 0, 0.3, rng), swaying_positions(260, 5, 1, 0.1, rng),
             swaying_positions(280, 7, 2, 0.0, rng)]
    generated = [np.repeat(m[:1], len(m), axis=0) for m in truth]  # a dancer who stands still
    (tmp_path / "contact-old-song.png").write_bytes(b"stale")
    paths = write_figures(tmp_path, ["DANCE_W_1", "DANCE_C_2", "DANCE_W_3"], ["waltz", "cha-cha", "waltz"],
                          truth, generated)
    assert [p.name for p in paths] == ["contact-DANCE_C_2.png", "contact-DANCE_W_1.png", "joint-speed.png"]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(p.name for p in paths)  # the stale sheet is gone
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    sheet = plt.imread(paths[0])
    plot = plt.imread(paths[2])
    cfg = FigureConfig()
    assert sheet.shape[1] == round(1.25 * 9 * cfg.dpi)  # 9 times side by side
    assert 2.5 * cfg.dpi < sheet.shape[0] < 5 * cfg.dpi  # two rows of 2 m-tall panels
    assert plot.shape[:2] == (round((1.7 * 3 + 0.8) * cfg.dpi), 10 * cfg.dpi)  # a row per song
    top, bottom = sheet[: sheet.shape[0] // 2], sheet[sheet.shape[0] // 2 :]
    assert not np.array_equal(top, bottom)  # the rows draw different motions
