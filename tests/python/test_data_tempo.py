"""Tempo augmentation: song features, motion and beats stretched together."""
import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from danceanyway.data.build import AugmentConfig, BuildConfig, build, parse_args
from danceanyway.data.features import frame_of
from danceanyway.data.sequence import DanceSequence
from danceanyway.data.stretch import sox_available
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
                                "--tempo", "0.95,1.05", "--tempo-source", "features", "--no-mirror"])
    assert config.augment == AugmentConfig(mirror=False, tempo_factors=(0.95, 1.05), tempo_source="features")
    assert not force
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


def _click_song(path: Path, seconds: float, bpm: float, rate: int = 44100) -> None:
    """A real MP3 (SoX-encoded) of a click track: a short noise burst on every beat."""
    t = np.arange(int(seconds * rate)) / rate
    rng = np.random.default_rng(0)
    phase = (t * bpm / 60.0) % 1.0
    signal = np.where(phase < 0.03, rng.standard_normal(len(t)) * np.exp(-phase * 200), 0.0)
    signal += 0.05 * np.sin(2 * np.pi * 220 * t)
    wav = path.with_suffix(".wav")
    pcm = (np.clip(signal, -1, 1) * 20000).astype("<i2")
    header = (b"RIFF" + (36 + pcm.nbytes).to_bytes(4, "little") + b"WAVEfmt " + (16).to_bytes(4, "little")
              + (1).to_bytes(2, "little") + (1).to_bytes(2, "little") + rate.to_bytes(4, "little")
              + (rate * 2).to_bytes(4, "little") + (2).to_bytes(2, "little") + (16).to_bytes(2, "little")
              + b"data" + pcm.nbytes.to_bytes(4, "little"))
    wav.write_bytes(header + pcm.tobytes())
    subprocess.run(["sox", "-V1", str(wav), str(path)], check=True)
    wav.unlink()


@pytest.mark.skipif(not sox_available(), reason="SoX is installed by scripts/setup.sh; run it first")
def test_tempo_from_audio_reanalyses_the_stretched_song(tmp_path):
    """--tempo-source audio: SoX stretches the song (pitch kept), the TypeScript engine finds
    the faster beats in it, and the motion is resampled to the same clock."""
    data = tmp_path / "data"
    for n in (1, 2):
        write_dwm_sequence(data / f"DANCE_R_{n}", 400, 25, phase=n)
        (data / f"DANCE_R_{n}" / "audio.mp3").unlink()
        _click_song(data / f"DANCE_R_{n}" / "audio.mp3", 20.0, 100.0)
    config, _ = parse_args(["--data", str(data), "--out", str(tmp_path / "out"), "--feature-cache",
                            str(tmp_path / "fc"), "--tempo", "0.8,1.25", "--no-mirror"])
    assert config.augment.tempo_source == "audio"
    out = build(config, progress=False)
    train = load_windows(out, "train")
    factor = np.round(train["tempo_factor"].astype(np.float64), 3)
    assert sorted(set(factor.tolist())) == [0.8, 1.0, 1.25]
    assert list((tmp_path / "stretched").glob("*-x1.25.wav"))  # the stretched songs are cached beside the features
    # Beats per window follow the stretched song: 100 BPM → 125 BPM in 7 s windows (≈ 11.7 → 14.6 beats).
    beats = {f: train["beat_count"][factor == f].mean() for f in (0.8, 1.0, 1.25)}
    assert beats[1.25] > 1.15 * beats[1.0] > 1.15 * 1.15 * beats[0.8] * 0.9
    assert abs(beats[1.25] / beats[1.0] - 1.25) < 0.12 and abs(beats[0.8] / beats[1.0] - 0.8) < 0.1
