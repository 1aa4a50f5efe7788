"""A dance on the 10 fps grid with its song features: what windows are cut from."""
from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from .features import FeatureFile, align_to_dance, frame_of
from .floor import FloorConfig, FloorFix, level_floor
from .motion import CM_PER_M, MOTION_FPS, poses_and_root, resample_motion, stretch_time
from .skeleton import mirror_positions
from .source import RawSequence, SkippedSequence


@dataclass
class DanceSequence:
    """positions_m (T, 23, 3) world metres at 10 fps; audio (T, 73) raw features;
    beat_times_seconds (K,) on the dance's clock (0 = frame 0)."""

    name: str
    genre: str
    audio_path: Path
    positions_m: np.ndarray
    audio: np.ndarray
    beat_times_seconds: np.ndarray
    mirrored: bool = False
    tempo_factor: float = 1.0

    @property
    def frames(self) -> int:
        return self.positions_m.shape[0]

    @property
    def minutes(self) -> float:
        return self.frames / MOTION_FPS / 60.0

    def beat_frames(self) -> np.ndarray:
        return frame_of(self.beat_times_seconds)

    def poses_and_root(self) -> tuple[np.ndarray, np.ndarray]:
        """Unit bones (T, 22, 3) float32 and root world path (T, 3) float32."""
        poses, root = poses_and_root(self.positions_m)
        return poses.astype(np.float32), root.astype(np.float32)

    def mirror(self) -> "DanceSequence":
        """Left/right-swapped copy, mirrored about the world Y-Z plane (root path too)."""
        return replace(self, positions_m=mirror_positions(self.positions_m), mirrored=not self.mirrored)

    def stretch(self, tempo_factor: float) -> "DanceSequence":
        """Song and dance played tempo_factor times faster together (motion and features
        resampled, beat times divided by the factor)."""
        positions = stretch_time(self.positions_m, tempo_factor)
        audio = stretch_time(self.audio.astype(np.float64), tempo_factor).astype(np.float32)
        frames = min(len(positions), len(audio))
        beats = self.beat_times_seconds / tempo_factor
        beats = beats[frame_of(beats) < frames]
        return replace(self, positions_m=positions[:frames], audio=audio[:frames], beat_times_seconds=beats,
                       tempo_factor=self.tempo_factor * tempo_factor)


def process_sequence(raw: RawSequence, features: FeatureFile, min_frames: int,
                     floor: FloorConfig = FloorConfig(level=False)) -> tuple[DanceSequence, FloorFix | None]:
    """Resample to 10 fps (low-pass), cm → m, level the floor (floor.py), align the song;
    SkippedSequence when unusable."""
    if raw.song_offset_seconds >= features.duration_seconds:
        raise SkippedSequence(raw.name, f"song offset {raw.song_offset_seconds:.2f} s is past the song's end "
                                        f"({features.duration_seconds:.2f} s)")
    positions = resample_motion(raw.positions_cm, raw.fps, MOTION_FPS) / CM_PER_M
    fix = None
    if floor.level:
        positions, fix = level_floor(positions, MOTION_FPS, floor)
    try:
        aligned = align_to_dance(features, raw.song_offset_seconds, positions.shape[0])
    except ValueError as err:
        raise SkippedSequence(raw.name, str(err)) from err
    if aligned.frames < min_frames:
        raise SkippedSequence(raw.name, f"too short: {aligned.frames} frames at 10 fps with song under them, "
                                        f"a window needs {min_frames}")
    sequence = DanceSequence(name=raw.name, genre=raw.genre, audio_path=raw.audio_path,
                             positions_m=positions[:aligned.frames], audio=aligned.features,
                             beat_times_seconds=aligned.beat_times_seconds)
    try:
        sequence.poses_and_root()
    except ValueError as err:
        raise SkippedSequence(raw.name, str(err)) from err
    return sequence, fix
