"""Audio features from the TypeScript analysis engine (the one implementation).

`npm run features -- <audio> --out <dir>` writes features.json + motion.f32
(ARCHITECTURE.md "Feature file"). This module runs it, caches its output per
song and code version, reads it back and aligns it with a dance's song offset.
"""
from __future__ import annotations

import hashlib
import json
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from tqdm import tqdm

from .motion import MOTION_FPS

FEATURE_DIM = 73
FEATURE_LAYOUT = (("mfcc", 0, 20), ("mfcc_delta", 20, 20), ("mfcc_delta2", 40, 20),
                  ("chroma_cens", 60, 12), ("onset_strength", 72, 1))
REPO_ROOT = Path(__file__).resolve().parents[3]
# The engine's entry point; what it imports is hashed into the cache key and build id.
FEATURE_CLI = Path("web/cli/features.ts")


def frame_of(time_seconds: np.ndarray | float) -> np.ndarray:
    """Motion frame of a time: round(10·t), halves rounded up as JavaScript's Math.round."""
    return np.floor(np.asarray(time_seconds, dtype=np.float64) * MOTION_FPS + 0.5).astype(np.int64)


@dataclass
class FeatureFile:
    """A song's features on the 10 fps grid: row k covers song time [k/10, (k+1)/10) s."""

    motion: np.ndarray  # (motionFrames, 73) float32
    beat_times_seconds: np.ndarray  # (K,) float64, song time
    duration_seconds: float
    tempo_bpm: float


def read_feature_file(folder: Path) -> FeatureFile:
    """Read features.json + the 10 fps matrix; ValueError naming the field on a mismatch."""
    meta_path = folder / "features.json"
    if not meta_path.is_file():
        raise FileNotFoundError(f"no features.json in {folder}")
    meta = json.loads(meta_path.read_text())
    for key in ("durationSeconds", "tempoBpm", "beatTimesSeconds", "motionFrames", "motionFps", "layout", "files"):
        if key not in meta:
            raise ValueError(f"{meta_path}: missing field {key!r}")
    if meta["motionFps"] != MOTION_FPS:
        raise ValueError(f"{meta_path}: motionFps expected {MOTION_FPS:g}, got {meta['motionFps']}")
    layout = tuple((e["name"], int(e["offset"]), int(e["size"])) for e in meta["layout"])
    if layout != FEATURE_LAYOUT:
        raise ValueError(f"{meta_path}: layout expected {FEATURE_LAYOUT}, got {layout}")
    frames = int(meta["motionFrames"])
    matrix_path = folder / meta["files"]["motion"]
    data = np.fromfile(matrix_path, dtype="<f4")
    if data.size != frames * FEATURE_DIM:
        raise ValueError(f"{matrix_path}: expected {frames}×{FEATURE_DIM} float32 values, got {data.size}")
    motion = data.reshape(frames, FEATURE_DIM).astype(np.float32)
    if not np.isfinite(motion).all():
        raise ValueError(f"{matrix_path}: non-finite feature values")
    return FeatureFile(motion=motion,
                       beat_times_seconds=np.asarray(meta["beatTimesSeconds"], dtype=np.float64),
                       duration_seconds=float(meta["durationSeconds"]), tempo_bpm=float(meta["tempoBpm"]))


def write_feature_file(folder: Path, motion: np.ndarray, beat_times_seconds: np.ndarray,
                       duration_seconds: float, tempo_bpm: float) -> None:
    """Write the 10 fps part of the feature file format (used to re-export and by tests)."""
    folder.mkdir(parents=True, exist_ok=True)
    motion = np.ascontiguousarray(motion, dtype="<f4")
    motion.tofile(folder / "motion.f32")
    meta = {"version": 1, "sampleRateHz": 22050, "hop": 512, "frameSize": 2048,
            "durationSeconds": duration_seconds, "tempoBpm": tempo_bpm,
            "beatTimesSeconds": [float(t) for t in beat_times_seconds],
            "analysisFrames": 0, "motionFrames": int(motion.shape[0]), "motionFps": MOTION_FPS,
            "layout": [{"name": n, "offset": o, "size": s} for n, o, s in FEATURE_LAYOUT],
            "files": {"analysis": "analysis.f32", "motion": "motion.f32"}}
    (folder / "analysis.f32").write_bytes(b"")
    (folder / "features.json").write_text(json.dumps(meta))


_IMPORT = re.compile(r"""(?:from|import)\s*\(?\s*['"]([^'"]+)['"]""")


def _engine_sources(entry: Path) -> tuple[list[Path], set[str]]:
    """Files reachable from entry through relative imports, and the packages they import."""
    seen: dict[Path, None] = {}
    packages: set[str] = set()
    todo = [entry.resolve()]
    while todo:
        path = todo.pop()
        if path in seen or not path.is_file():
            continue
        seen[path] = None
        for spec in _IMPORT.findall(path.read_text(encoding="utf-8", errors="replace")):
            if spec.startswith("."):
                todo.append((path.parent / spec).resolve())
            elif not spec.startswith("node:"):
                packages.add("/".join(spec.split("/")[:2]) if spec.startswith("@") else spec.split("/")[0])
    return sorted(seen), packages


def feature_code_version(repo_root: Path = REPO_ROOT) -> str:
    """Hash of what makes the features: the CLI's import graph and its packages' versions.

    Only code the feature CLI reaches counts, so edits elsewhere in web/ (the UI, the
    worker) keep the cached features and the dataset build.
    """
    digest = hashlib.sha256()
    files, packages = _engine_sources(repo_root / FEATURE_CLI)
    for file in files:
        digest.update(str(file.relative_to(repo_root.resolve())).encode())
        digest.update(file.read_bytes())
    for package in sorted(packages):
        manifest = repo_root / "node_modules" / package / "package.json"
        version = json.loads(manifest.read_text()).get("version", "?") if manifest.is_file() else "missing"
        digest.update(f"{package}@{version}".encode())
    return digest.hexdigest()[:16]


def file_sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


@dataclass
class FeatureCache:
    """Feature files per (song content, engine version) under cache_dir."""

    cache_dir: Path
    repo_root: Path = REPO_ROOT
    timeout_seconds: float = 900.0
    failures: dict[Path, str] = field(default_factory=dict)  # audio → engine message from a batch run

    def entry(self, audio_path: Path, code_version: str) -> Path:
        return self.cache_dir / f"{file_sha256(audio_path)[:20]}-{code_version}"

    def features_for(self, audio_path: Path, code_version: str) -> FeatureFile:
        """Cached features of a song, computing them with the Node engine when absent."""
        if audio_path in self.failures:
            raise RuntimeError(self.failures[audio_path])
        folder = self.entry(audio_path, code_version)
        if not (folder / "features.json").is_file():
            self._compute(audio_path, folder)
        return read_feature_file(folder)

    def prefetch(self, audio_paths: list[Path], code_version: str, progress: bool = True) -> None:
        """Compute every missing song in one `--batch` run (one Node start-up for all)."""
        todo = {}
        for audio in dict.fromkeys(a for a in audio_paths if a.is_file()):
            folder = self.entry(audio, code_version)
            if not (folder / "features.json").is_file():
                todo[audio] = folder
        if not todo:
            return
        self.cache_dir.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix="batch.", dir=self.cache_dir))
        work = {audio: staging / f"{i:04d}" for i, audio in enumerate(todo)}
        listing = staging / "songs.tsv"
        listing.write_text("".join(f"{a.resolve()}\t{w}\n" for a, w in work.items()))
        command = ["npm", "run", "--silent", "features", "--", "--batch", str(listing)]
        bar = tqdm(total=len(todo), desc="song features", unit="song", disable=not progress, file=sys.stderr)
        try:
            with subprocess.Popen(command, cwd=self.repo_root, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                  text=True) as engine:
                for line in engine.stderr:
                    self._note_batch_line(line.strip(), work, bar)
            for audio, folder in work.items():
                try:
                    read_feature_file(folder)
                except (FileNotFoundError, ValueError) as err:
                    self.failures.setdefault(audio, f"`{' '.join(command)}` gave no features for {audio}: {err}")
                    continue
                target = todo[audio]
                if target.exists():
                    shutil.rmtree(target)
                folder.rename(target)
        finally:
            bar.close()
            shutil.rmtree(staging, ignore_errors=True)

    def _note_batch_line(self, line: str, work: dict[Path, Path], bar: tqdm) -> None:
        for audio in work:
            name = str(audio.resolve())
            if line.startswith(f"error: {name}:"):
                self.failures[audio] = f"feature engine: {line[len('error: '):]}"
                bar.update(1)
            elif line.startswith(f"{name}:"):
                bar.update(1)

    def _compute(self, audio_path: Path, folder: Path) -> None:
        folder.parent.mkdir(parents=True, exist_ok=True)
        work = Path(tempfile.mkdtemp(prefix=folder.name + ".", dir=folder.parent))
        command = ["npm", "run", "--silent", "features", "--", str(audio_path.resolve()), "--out", str(work)]
        try:
            done = subprocess.run(command, cwd=self.repo_root, capture_output=True, text=True,
                                  timeout=self.timeout_seconds)
            if done.returncode != 0:
                tail = (done.stderr or done.stdout).strip()[-800:]
                raise RuntimeError(f"`{' '.join(command)}` failed ({done.returncode}): {tail}")
            read_feature_file(work)
            if folder.exists():
                shutil.rmtree(folder)
            work.rename(folder)
        finally:
            if work.exists():
                shutil.rmtree(work)


@dataclass
class AlignedAudio:
    """Song features and beats on a dance's own 10 fps motion grid."""

    features: np.ndarray  # (T, 73) row i = song row round(10·offset) + i
    beat_times_seconds: np.ndarray  # (K,) dance time (0 = motion frame 0), within [0, T/10)
    frames: int  # T: motion frames that have song under them


def align_to_dance(features: FeatureFile, song_offset_seconds: float, motion_frames: int) -> AlignedAudio:
    """Cut the song's features and beats to the stretch the dance covers.

    Motion frame i plays at song time offset + i/10, so it takes song row
    round(10·offset) + i. The dance is cut where the song's features end.
    """
    first_row = int(frame_of(song_offset_seconds))
    rows = min(motion_frames, features.motion.shape[0] - first_row)
    if rows <= 0:
        raise ValueError(f"song offset {song_offset_seconds:.2f} s is past the song's end "
                         f"({features.duration_seconds:.2f} s)")
    beats = features.beat_times_seconds - song_offset_seconds
    beats = beats[(frame_of(beats) >= 0) & (frame_of(beats) < rows)]
    return AlignedAudio(features=features.motion[first_row:first_row + rows].copy(),
                        beat_times_seconds=beats, frames=rows)
