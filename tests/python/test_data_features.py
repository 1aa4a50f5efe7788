"""Feature files (the TypeScript engine's format) and their alignment with a dance."""
import json

import numpy as np
import pytest

from danceanyway.data.features import (FEATURE_DIM, FeatureFile, align_to_dance, feature_code_version, frame_of,
                                       read_feature_file, write_feature_file)
from data_synth import song_features


def test_round_trip_and_layout_check(tmp_path):
    motion, beats = song_features(12.0)
    write_feature_file(tmp_path, motion, beats, 12.0, 120.0)
    back = read_feature_file(tmp_path)
    np.testing.assert_array_equal(back.motion, motion)
    np.testing.assert_allclose(back.beat_times_seconds, beats)
    assert back.motion.shape == (120, FEATURE_DIM) and back.tempo_bpm == 120.0
    meta = json.loads((tmp_path / "features.json").read_text())
    meta["layout"][0]["size"] = 13
    (tmp_path / "features.json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match="layout expected"):
        read_feature_file(tmp_path)


def test_truncated_matrix_is_rejected(tmp_path):
    motion, beats = song_features(5.0)
    write_feature_file(tmp_path, motion, beats, 5.0, 120.0)
    (tmp_path / "motion.f32").write_bytes((tmp_path / "motion.f32").read_bytes()[:-4])
    with pytest.raises(ValueError, match=r"expected 50×73 float32 values, got 3649"):
        read_feature_file(tmp_path)


def test_frame_of_rounds_halves_up_like_javascript():
    assert frame_of(np.array([0.04, 0.05, 0.15, 0.25, -0.05])).tolist() == [0, 1, 2, 3, 0]


def test_alignment_takes_rows_from_the_song_offset_and_shifts_beats():
    motion, _ = song_features(30.0)
    beats = np.array([5.0, 6.23, 6.3, 10.0, 29.0])
    features = FeatureFile(motion=motion, beat_times_seconds=beats, duration_seconds=30.0, tempo_bpm=100.0)
    offset = 156 / 25  # 6.24 s: first row round(62.4) = 62
    aligned = align_to_dance(features, offset, motion_frames=400)
    assert aligned.frames == 300 - 62
    assert aligned.features[0, 0] == 62 and aligned.features[10, 0] == 72
    np.testing.assert_allclose(aligned.beat_times_seconds, [6.23 - offset, 6.3 - offset, 10.0 - offset, 29 - offset])
    assert frame_of(aligned.beat_times_seconds).tolist() == [0, 1, 38, 228]


def test_offset_past_song_end_raises():
    motion, beats = song_features(10.0)
    features = FeatureFile(motion=motion, beat_times_seconds=beats, duration_seconds=10.0, tempo_bpm=120.0)
    with pytest.raises(ValueError, match="past the song's end"):
        align_to_dance(features, 10.5, 100)


def test_feature_code_version_follows_the_cli_import_graph_only(tmp_path):
    (tmp_path / "web" / "cli").mkdir(parents=True)
    (tmp_path / "web" / "audio").mkdir()
    (tmp_path / "node_modules" / "meyda").mkdir(parents=True)
    (tmp_path / "node_modules" / "meyda" / "package.json").write_text('{"version": "5.6.3"}')
    (tmp_path / "web" / "cli" / "features.ts").write_text("import { a } from '../audio/a.ts';\n")
    (tmp_path / "web" / "audio" / "a.ts").write_text("import Meyda from 'meyda';\nimport type { B } from './b.ts';\n")
    (tmp_path / "web" / "audio" / "b.ts").write_text("export type B = number;\n")
    (tmp_path / "web" / "audio" / "worker.ts").write_text("export const unrelated = 1;\n")
    first = feature_code_version(tmp_path)
    (tmp_path / "web" / "audio" / "worker.ts").write_text("export const unrelated = 2;\n")
    assert feature_code_version(tmp_path) == first
    (tmp_path / "web" / "audio" / "b.ts").write_text("export type B = string;\n")
    second = feature_code_version(tmp_path)
    assert second != first
    (tmp_path / "node_modules" / "meyda" / "package.json").write_text('{"version": "5.7.0"}')
    assert feature_code_version(tmp_path) != second
