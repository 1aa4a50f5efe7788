"""Extra (a), on real time-stretched audio: does the dance's step rate follow the song's tempo?

For up to `songs` test sequences of different genres, the song under the dance is played
at each tempo factor by SoX (`tempo -m`: pitch kept; data/stretch.py, the same stretch
the training build uses), its features and beats are computed again by the TypeScript
engine, and the model dances to it. The exponent is the slope of log(motion-beat rate)
against log(tempo factor): 1 = the dance scales with the tempo, 0 = it ignores it.
Without SoX the feature rows are resampled instead (extras.stretch_song), and the
result says so.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..data.features import FeatureCache, align_to_dance, feature_code_version, frame_of
from ..data.motion import MOTION_FPS
from ..data.stretch import MARGIN_SECONDS, StretchError, StretchJob, sox_available, stretched_audio
from .extras import ExtrasConfig, tempo_scaling
from .sequences import Sequence


def pick_songs(sequences: list[Sequence], count: int) -> list[Sequence]:
    """One sequence per genre first (in split order), then more of the same genres."""
    firsts, rest, seen = [], [], set()
    for seq in sequences:
        (rest if seq.genre in seen else firsts).append(seq)
        seen.add(seq.genre)
    return (firsts + rest)[:count]


def song_sources(dataset_root: Path) -> dict[str, tuple[Path, float]]:
    """name → (song file, song offset seconds) from the build's report.json."""
    report = json.loads((dataset_root / "report.json").read_text())
    return {s["name"]: (Path(s["audioPath"]), float(s["songOffsetSeconds"])) for s in report["sequences"]}


class AudioStretcher:
    """A sequence's song, as danced to, played `factor` times faster (SoX + the TS engine)."""

    def __init__(self, dataset_root: Path, cache_dir: Path) -> None:
        self.sources = song_sources(dataset_root)
        self.cache_dir = cache_dir
        self.features = FeatureCache(cache_dir / "features")
        self.code_version = feature_code_version()

    def __call__(self, seq: Sequence, factor: float) -> tuple[np.ndarray, np.ndarray]:
        audio_path, offset = self.sources[seq.name]
        start = max(0.0, offset - MARGIN_SECONDS)
        job = StretchJob(audio_path, round(start, 3), round(offset - start + seq.frames / MOTION_FPS + MARGIN_SECONDS, 3),
                         factor)
        wav = stretched_audio([job], self.cache_dir / "stretched")[job]
        feats = self.features.features_for(wav, self.code_version)
        frames = int(round(seq.frames / factor))
        aligned = align_to_dance(feats, (offset - start) / factor, frames)
        return aligned.features, frame_of(aligned.beat_times_seconds)


def tempo_scaling_songs(dancer, sequences: list[Sequence], dataset_root: Path, cache_dir: Path,
                        cfg: ExtrasConfig, songs: int = 3) -> dict:
    """Extra (a) on `songs` sequences: per song the rows and exponent, and the stretch used."""
    stretch, why = None, "SoX not installed"
    if sox_available():
        try:
            stretch = AudioStretcher(dataset_root, cache_dir)
        except (OSError, KeyError, ValueError) as err:  # a build without report.json's song list
            why = f"the dataset build names no song files: {err}"
    results = []
    for seq in pick_songs(sequences, songs):
        how, scaling = "audio", None
        if stretch is None:
            how = f"features ({why})"
        else:
            try:
                scaling = tempo_scaling(dancer, seq.audio, seq.beat_frames, cfg,
                                        stretch=lambda factor, seq=seq: stretch(seq, factor))
            except (StretchError, RuntimeError, OSError, ValueError, KeyError) as err:  # a song SoX or the engine cannot read
                how = f"features (the song could not be stretched: {str(err)[:160]})"
        if scaling is None:
            scaling = tempo_scaling(dancer, seq.audio, seq.beat_frames, cfg)
        results.append({"song": seq.name, "genre": seq.genre, "seconds": round(seq.frames / cfg.fps, 1),
                        "stretch": how, **scaling})
    exponents = [r["exponent"] for r in results if r["exponent"] is not None]
    audio = all(r["stretch"] == "audio" for r in results)
    return {"stretch": "audio (SoX tempo, pitch kept; features and beats re-analysed)" if audio else
            "feature rows resampled for some songs (see each song's stretch)", "songs": results,
            "exponentMedian": float(np.median(exponents)) if exponents else None,
            "songsAtLeast0.7": int(sum(e >= 0.7 for e in exponents))}
