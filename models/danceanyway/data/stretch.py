"""Tempo augmentation from the audio itself: the song time-stretched with its pitch kept.

Resampling the feature rows in time (`DanceSequence.stretch`, the `features` source) keeps
each beat's MFCC and chroma but not what a faster song sounds like to the beat tracker
and the onset envelope. With the `audio` source the song is time-stretched by SoX's
WSOLA `tempo -m` (pitch kept), its features and beats are computed again by the
TypeScript engine, and the motion is resampled to match: the network sees the tempo
the engine will measure on a user's song played that fast.

Only the stretch of song under the dance (plus a margin) is stretched, so a 4-minute
song with a 1-minute dance costs a second of SoX per factor.
"""
from __future__ import annotations

import hashlib
import shutil
import subprocess
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from .features import file_sha256

MARGIN_SECONDS = 2.0
SOX = "sox"


class StretchError(RuntimeError):
    pass


@dataclass(frozen=True)
class StretchJob:
    """Song seconds [start, start + duration) of `audio`, played `factor` times faster."""

    audio: Path
    start_seconds: float
    duration_seconds: float
    factor: float

    def key(self, song_hash: str) -> str:
        spec = f"{song_hash}:{self.start_seconds:.3f}:{self.duration_seconds:.3f}:{self.factor:.4f}"
        return f"{song_hash[:16]}-{hashlib.sha256(spec.encode()).hexdigest()[:12]}-x{self.factor:g}.wav"


def sox_available() -> bool:
    return shutil.which(SOX) is not None


def require_sox() -> None:
    if not sox_available():
        raise StretchError("tempo augmentation from audio needs SoX with MP3 support: "
                           "`sudo apt-get install sox libsox-fmt-mp3` (or `bash scripts/setup.sh all`), "
                           "or build with --tempo-source features")


def stretch_command(job: StretchJob, out: Path) -> list[str]:
    # -G: guard against clipping (the stretch overshoots on loud songs); -D: no dither,
    # so the same input gives the same bytes on every machine; 16-bit like the sources.
    return [SOX, "-G", "-D", "-V1", str(job.audio), "-b", "16", str(out),
            "trim", f"{job.start_seconds:.3f}", f"{job.duration_seconds:.3f}", "tempo", "-m", f"{job.factor:g}"]


def stretched_audio(jobs: list[StretchJob], cache_dir: Path, workers: int = 2) -> dict[StretchJob, Path]:
    """Each job's stretched WAV, made with SoX where the cache lacks it."""
    require_sox()
    cache_dir.mkdir(parents=True, exist_ok=True)
    hashes = {audio: file_sha256(audio) for audio in {j.audio for j in jobs}}
    paths = {job: cache_dir / job.key(hashes[job.audio]) for job in jobs}

    def make(job: StretchJob) -> None:
        out = paths[job]
        if out.is_file():
            return
        partial = out.with_suffix(".partial.wav")
        done = subprocess.run(stretch_command(job, partial), capture_output=True, text=True)
        if done.returncode != 0 or not partial.is_file():
            partial.unlink(missing_ok=True)
            raise StretchError(f"sox failed on {job.audio} (×{job.factor:g}): {done.stderr.strip()[-400:]}")
        partial.rename(out)

    with ThreadPoolExecutor(max_workers=max(1, workers)) as pool:
        list(pool.map(make, jobs))
    return paths
