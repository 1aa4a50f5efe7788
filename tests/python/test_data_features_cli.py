"""The real feature engine (`npm run features`) through the build's feature cache."""
import wave

import numpy as np
import pytest

from danceanyway.data.features import REPO_ROOT, FeatureCache, feature_code_version

CLI = REPO_ROOT / "web" / "cli" / "features.ts"


def write_click_track(path, seconds: float = 10.0, bpm: float = 120.0, rate: int = 22050) -> np.ndarray:
    """16-bit mono WAV with a short decaying 1 kHz click on every beat; returns the beat times."""
    t = np.arange(int(seconds * rate)) / rate
    beats = np.arange(0.5, seconds - 0.2, 60.0 / bpm)
    signal = np.zeros_like(t)
    for b in beats:
        i = int(b * rate)
        n = min(len(t) - i, int(0.05 * rate))
        signal[i:i + n] += np.sin(2 * np.pi * 1000 * t[:n]) * np.exp(-t[:n] / 0.01)
    with wave.open(str(path), "wb") as out:
        out.setnchannels(1)
        out.setsampwidth(2)
        out.setframerate(rate)
        out.writeframes((0.8 * signal * 32767).astype("<i2").tobytes())
    return beats


@pytest.mark.skipif(not CLI.is_file(), reason="web/cli/features.ts (the audio engine's CLI) not written yet")
def test_feature_engine_output_is_read_and_cached(tmp_path):
    beats = write_click_track(tmp_path / "clicks.wav")
    cache = FeatureCache(tmp_path / "cache")
    version = feature_code_version()
    features = cache.features_for(tmp_path / "clicks.wav", version)
    assert features.motion.shape == (100, 73) and features.duration_seconds == pytest.approx(10.0, abs=0.01)
    intervals = np.diff(features.beat_times_seconds)
    assert np.median(intervals) == pytest.approx(0.5, abs=0.03)
    nearest = np.abs(features.beat_times_seconds[:, None] - beats[None]).min(axis=1)
    assert np.median(nearest) < 0.05
    entry = cache.entry(tmp_path / "clicks.wav", version)
    stamp = (entry / "features.json").stat().st_mtime_ns
    cache.features_for(tmp_path / "clicks.wav", version)
    assert (entry / "features.json").stat().st_mtime_ns == stamp  # served from the cache


def test_failing_engine_reports_the_command(tmp_path):
    (tmp_path / "broken.mp3").write_bytes(b"\x00" * 64)
    with pytest.raises(RuntimeError, match="npm run --silent features -- .*broken.mp3"):
        FeatureCache(tmp_path / "cache").features_for(tmp_path / "broken.mp3", "v")
    assert not any((tmp_path / "cache").glob("*/features.json"))
