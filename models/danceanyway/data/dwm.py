"""Loader for the Dance with Melody format (Tang, Jia & Mao, ACM MM 2018).

One folder per dance, named DANCE_<genre letter>_<n>:
- audio.mp3: the whole song;
- config.json: {"start_position": S, "end_position": E}, song frames at 25 fps;
- skeletons.json: {"length": N, "center": [N][3], "skeletons": [N][23][3]}, 25 fps,
  centimetres, Y up; skeletons are root-relative, center is the root's world
  position, so world joint j = center + skeletons[j] (the root itself is
  center + skeletons[2]). N may differ from E − S by a few frames: N and S are
  trusted, E is not used.
"""
from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np

from .skeleton import NUM_JOINTS
from .source import RawSequence, SkippedSequence, check_finite

DWM_FPS = 25.0
GENRES = {"C": "cha-cha", "R": "rumba", "T": "tango", "W": "waltz"}
_FOLDER = re.compile(r"^DANCE_([A-Z])_\d+$")


def genre_of(folder_name: str) -> str:
    """Genre letter from a DANCE_<letter>_<n> folder name (C, R, T, W)."""
    match = _FOLDER.match(folder_name)
    if not match:
        raise ValueError(f"not a Dance with Melody folder name: {folder_name!r} (expected DANCE_<letter>_<n>)")
    return match.group(1)


def find_sequences(root: Path) -> list[Path]:
    """All DANCE_* folders under root, sorted by name."""
    if not root.is_dir():
        raise FileNotFoundError(f"Dance with Melody folder not found: {root}")
    return sorted(p for p in root.iterdir() if p.is_dir() and _FOLDER.match(p.name))


def _read_json(name: str, path: Path) -> dict:
    if not path.is_file():
        raise SkippedSequence(name, f"missing {path.name}")
    try:
        return json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise SkippedSequence(name, f"{path.name} is not valid JSON ({err})") from err


def load_dwm_sequence(folder: Path) -> RawSequence:
    """Read one DANCE_* folder; raises SkippedSequence with the reason when unusable."""
    name = folder.name
    genre = genre_of(name)
    audio = folder / "audio.mp3"
    if not audio.is_file():
        raise SkippedSequence(name, "missing song (no audio.mp3): motion only")
    config = _read_json(name, folder / "config.json")
    if "start_position" not in config:
        raise SkippedSequence(name, "config.json has no start_position")
    start = config["start_position"]
    if not isinstance(start, (int, float)) or start < 0:
        raise SkippedSequence(name, f"config.json start_position must be a number ≥ 0, got {start!r}")
    raw = _read_json(name, folder / "skeletons.json")
    for key in ("length", "center", "skeletons"):
        if key not in raw:
            raise SkippedSequence(name, f"skeletons.json has no {key!r}")
    length = int(raw["length"])
    try:
        center = np.asarray(raw["center"], dtype=np.float64)
        relative = np.asarray(raw["skeletons"], dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise SkippedSequence(name, f"skeletons.json arrays are ragged or not numeric ({err})") from err
    if relative.ndim != 3 or relative.shape[1:] != (NUM_JOINTS, 3):
        raise SkippedSequence(name, f"skeletons must be (N, {NUM_JOINTS}, 3), got {relative.shape}")
    if center.ndim != 2 or center.shape[1] != 3:
        raise SkippedSequence(name, f"center must be (N, 3), got {center.shape}")
    if min(len(center), len(relative)) < length:
        raise SkippedSequence(name, f"length says {length} frames but center has {len(center)}, "
                                    f"skeletons {len(relative)}")
    positions = center[:length, None, :] + relative[:length]
    check_finite(name, positions)
    return RawSequence(name=name, genre=genre, positions_cm=positions, fps=DWM_FPS,
                       audio_path=audio, song_offset_seconds=float(start) / DWM_FPS)
