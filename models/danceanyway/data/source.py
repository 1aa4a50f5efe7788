"""What every dataset loader returns: raw world-space motion plus where its song is."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np


class SkippedSequence(Exception):
    """A sequence that cannot be used; `reason` goes into the build report."""

    def __init__(self, name: str, reason: str) -> None:
        super().__init__(f"{name}: {reason}")
        self.name = name
        self.reason = reason


@dataclass
class RawSequence:
    """One dance as recorded, before resampling.

    positions_cm: (N, 23, 3) world joint positions in the canonical joint order,
    centimetres, Y up. Motion frame i plays at song time
    song_offset_seconds + i / fps.
    """

    name: str
    genre: str
    positions_cm: np.ndarray
    fps: float
    audio_path: Path
    song_offset_seconds: float

    @property
    def duration_seconds(self) -> float:
        return self.positions_cm.shape[0] / self.fps


def check_finite(name: str, positions: np.ndarray) -> None:
    """Raise SkippedSequence when positions hold NaN or infinity."""
    bad = ~np.isfinite(positions)
    if bad.any():
        frames = np.unique(np.argwhere(bad)[:, 0])
        raise SkippedSequence(name, f"non-finite joint positions in {frames.size} frames (first: {frames[0]})")
