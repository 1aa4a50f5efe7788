"""Dance with Melody loader on tiny folders in the real format."""
import json

import numpy as np
import pytest

from danceanyway.data.dwm import find_sequences, genre_of, load_dwm_sequence
from danceanyway.data.source import SkippedSequence
from data_synth import dancer_cm, write_dwm_sequence


def test_world_positions_are_center_plus_relative_and_length_is_trusted(tmp_path):
    folder = tmp_path / "DANCE_W_3"
    write_dwm_sequence(folder, frames=60, start_position=75, end_offset=4)
    raw = json.loads((folder / "skeletons.json").read_text())
    raw["center"].append([0, 0, 0])  # one extra frame beyond length: ignored
    raw["skeletons"].append(raw["skeletons"][-1])
    (folder / "skeletons.json").write_text(json.dumps(raw))
    seq = load_dwm_sequence(folder)
    center, rel = dancer_cm(60, 25.0)
    assert seq.positions_cm.shape == (60, 23, 3) and seq.fps == 25.0 and seq.genre == "W"
    np.testing.assert_allclose(seq.positions_cm, center[:, None] + rel, atol=2e-3)
    assert seq.song_offset_seconds == pytest.approx(3.0)
    assert seq.audio_path == folder / "audio.mp3"


def test_find_sequences_and_genres(tmp_path):
    for name in ("DANCE_C_2", "DANCE_R_10", "notes", "DANCE_x"):
        (tmp_path / name).mkdir()
    assert [p.name for p in find_sequences(tmp_path)] == ["DANCE_C_2", "DANCE_R_10"]
    assert genre_of("DANCE_T_5") == "T"
    with pytest.raises(ValueError, match="DANCE_<letter>_<n>"):
        genre_of("dance")


def _skip_reason(folder):
    with pytest.raises(SkippedSequence) as info:
        load_dwm_sequence(folder)
    return info.value.reason


def test_motion_only_folder_is_skipped(tmp_path):
    write_dwm_sequence(tmp_path / "DANCE_C_9", 60, 0, audio=False)
    assert "missing song" in _skip_reason(tmp_path / "DANCE_C_9")


def test_missing_skeleton_is_skipped(tmp_path):
    write_dwm_sequence(tmp_path / "DANCE_C_1", 60, 0)
    (tmp_path / "DANCE_C_1" / "skeletons.json").unlink()
    assert _skip_reason(tmp_path / "DANCE_C_1") == "missing skeletons.json"


def test_nan_is_skipped_with_frame(tmp_path):
    folder = tmp_path / "DANCE_R_1"
    write_dwm_sequence(folder, 60, 0)
    text = (folder / "skeletons.json").read_text()
    raw = json.loads(text)
    raw["skeletons"][17][5][1] = float("nan")
    (folder / "skeletons.json").write_text(json.dumps(raw))  # Python writes NaN as the token NaN
    assert "non-finite joint positions in 1 frames (first: 17)" in _skip_reason(folder)


def test_short_arrays_and_bad_config_are_skipped(tmp_path):
    folder = tmp_path / "DANCE_R_2"
    write_dwm_sequence(folder, 60, 0)
    raw = json.loads((folder / "skeletons.json").read_text())
    raw["length"] = 80
    (folder / "skeletons.json").write_text(json.dumps(raw))
    assert "length says 80 frames" in _skip_reason(folder)
    (folder / "config.json").write_text(json.dumps({"end_position": 5}))
    assert "no start_position" in _skip_reason(folder)
