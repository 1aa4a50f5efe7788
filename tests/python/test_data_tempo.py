"""Tempo augmentation: song features, motion and beats stretched together."""
import json
from pathlib import Path

import numpy as np

from danceanyway.data.build import AugmentConfig, BuildConfig, build, parse_args
from danceanyway.data.features import frame_of
from danceanyway.data.sequence import DanceSequence
from danceanyway.data.windows import load_windows
from data_synth import TEMPLATE_CM, cache_features, write_dwm_sequence


def _sequence(frames: int = 300) -> DanceSequence:
    t = np.arange(frames) / 10
    positions = np.repeat(TEMPLATE_CM[None] / 100, frames, axis=0)
    positions = positions + np.stack([np.sin(2 * np.pi * 0.2 * t), np.zeros(frames), 0.1 * t], axis=1)[:, None]
    audio = np.zeros((frames, 73), np.float32)
    audio[:, 1] = np.cos(2 * np.pi * 0.2 * t)
    return DanceSequence(name="DANCE_W_1", genre="W", audio_path=Path("song.mp3"), positions_m=positions,
                         audio=audio, beat_times_seconds=np.arange(0.5, 30.0, 2.5))


def test_stretch_moves_motion_song_and_beats_together():
    seq = _sequence()
    fast = seq.stretch(1.05)
    assert fast.tempo_factor == 1.05 and abs(fast.frames - 300 / 1.05) <= 1
    np.testing.assert_allclose(fast.beat_times_seconds, seq.beat_times_seconds[:len(fast.beat_times_seconds)] / 1.05)
    k = np.arange(20, fast.frames - 20)
    t_original = k * 1.05 / 10
    np.testing.assert_allclose(fast.positions_m[k, 2, 0], np.sin(2 * np.pi * 0.2 * t_original), atol=0.01)
    np.testing.assert_allclose(fast.audio[k, 1], np.cos(2 * np.pi * 0.2 * t_original), atol=0.01)
    # the feature peak and the motion peak stay at the same frame
    assert np.argmax(fast.audio[k, 1]) == np.argmax(np.cos(2 * np.pi * 0.2 * t_original))
    assert (frame_of(fast.beat_times_seconds) < fast.frames).all()


def test_build_with_tempo_factors_adds_stretched_train_windows(tmp_path):
    data, cache = tmp_path / "data", tmp_path / "fc"
    for n in (1, 2):
        write_dwm_sequence(data / f"DANCE_R_{n}", 400, 0, phase=n)
        cache_features(cache, data / f"DANCE_R_{n}" / "audio.mp3", 20.0)
    config, force = parse_args(["--data", str(data), "--out", str(tmp_path / "out"), "--feature-cache", str(cache),
                                "--tempo", "0.95,1.05", "--no-mirror"])
    assert config.augment == AugmentConfig(mirror=False, tempo_factors=(0.95, 1.05)) and not force
    out = build(config, progress=False)
    train = load_windows(out, "train")
    factors = sorted({round(float(f), 3) for f in train["tempo_factor"]})
    assert factors == [0.95, 1.0, 1.05] and not train["mirrored"].any()
    assert set(load_windows(out, "test")["tempo_factor"].tolist()) == {1.0}
    report = json.loads((out / "report.json").read_text())
    assert report["windows"]["train"]["tempoStretched"] == int((train["tempo_factor"] != 1).sum()) > 0
    plain = build(BuildConfig(data=data, out=tmp_path / "out", feature_cache=cache,
                              augment=AugmentConfig(mirror=False)), progress=False)
    assert plain != out  # another config, another build
