"""Loader for AIST++ (keypoints3d pkl, COCO-17 joints, 60 fps, cm, Y up).

Layout: <root>/keypoints3d/<sequence>.pkl (key keypoints3d_optim, else
keypoints3d: (N, 17, 3)), <root>/splits/crossmodal_{train,val,test}.txt and
<root>/ignore_list.txt; music <music>/<id>.wav with the id the sequence name's
second-to-last "_" field (gBR_sBM_cAll_d04_mBR0_ch01 → mBR0). The dance starts
with the song (offset 0). Genre: the music id's two letters (BR, PO, …).

COCO-17 → canonical 23 (DWM proportions measured on the shared data, see
skeleton.py; they keep the bone directions in the distribution the networks
are trained on):
- shoulders, elbows, hips, knees, ankles: the COCO joints of the same side;
- head_a / head_b: right / left ear (head_b sits to the left of head_a in DWM);
- spine: mid-hip + 0.32·(mid-shoulder − mid-hip) (DWM waist point: 0.320 ± 0.036);
- arm points along elbow→COCO wrist (the DWM forearm end, 24–25 cm from the
  elbow, is taken as the wrist): right_wrist 0.44, right_hand 1.0,
  right_hand_extra 1.09; left_wrist 0.64, left_hand 1.0, left_hand_extra 0.45
  (DWM's own asymmetric marker positions, projected on the forearm);
- heel / toe: ankle + offsets in the foot frame (forward = horizontal body
  facing from the hip line, up, inward), DWM means: heel (−6.6, −6.0, +6.0) cm,
  toe (+10.0, −11.3, 0) cm. COCO has no foot points, so the feet stay rigid and
  point where the pelvis faces.
"""
from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np

from .skeleton import JOINT_NAMES, NUM_JOINTS
from .source import RawSequence, SkippedSequence, check_finite

AIST_FPS = 60.0
COCO = {name: i for i, name in enumerate((
    "nose", "left_eye", "right_eye", "left_ear", "right_ear", "left_shoulder", "right_shoulder",
    "left_elbow", "right_elbow", "left_wrist", "right_wrist", "left_hip", "right_hip",
    "left_knee", "right_knee", "left_ankle", "right_ankle"))}
SPINE_FRACTION = 0.32
FOREARM_FRACTIONS = {"right_wrist": 0.44, "right_hand": 1.0, "right_hand_extra": 1.09,
                     "left_wrist": 0.64, "left_hand": 1.0, "left_hand_extra": 0.45}
HEEL_OFFSET_CM = np.array([-6.6, -6.0, 6.0])  # forward, up, inward
TOE_OFFSET_CM = np.array([10.0, -11.3, 0.0])
SPLIT_NAMES = ("train", "val", "test")


def music_id(sequence_name: str) -> str:
    fields = sequence_name.split("_")
    if len(fields) < 2:
        raise ValueError(f"AIST++ sequence name {sequence_name!r} has no music id field")
    return fields[-2]


def genre_of(sequence_name: str) -> str:
    return music_id(sequence_name)[1:3]


def coco17_to_canonical(keypoints: np.ndarray) -> np.ndarray:
    """(N, 17, 3) COCO-17 → (N, 23, 3) canonical joints, same unit (cm expected)."""
    k = {name: keypoints[:, i] for name, i in COCO.items()}
    out = np.zeros((keypoints.shape[0], NUM_JOINTS, 3), dtype=np.float64)
    idx = {name: i for i, name in enumerate(JOINT_NAMES)}
    for side in ("left", "right"):
        for part in ("shoulder", "elbow", "hip", "knee", "ankle"):
            out[:, idx[f"{side}_{part}"]] = k[f"{side}_{part}"]
    out[:, idx["head_a"]] = k["right_ear"]
    out[:, idx["head_b"]] = k["left_ear"]
    mid_hip = (k["left_hip"] + k["right_hip"]) / 2
    mid_shoulder = (k["left_shoulder"] + k["right_shoulder"]) / 2
    out[:, idx["spine"]] = mid_hip + SPINE_FRACTION * (mid_shoulder - mid_hip)
    for joint, fraction in FOREARM_FRACTIONS.items():
        side = joint.split("_")[0]
        elbow, wrist = k[f"{side}_elbow"], k[f"{side}_wrist"]
        out[:, idx[joint]] = elbow + fraction * (wrist - elbow)
    up = np.array([0.0, 1.0, 0.0])
    left_axis = k["left_hip"] - k["right_hip"]
    left_axis[:, 1] = 0.0
    left_axis /= np.maximum(np.linalg.norm(left_axis, axis=1, keepdims=True), 1e-9)
    forward = np.cross(left_axis, up)
    for side, inward in (("left", -left_axis), ("right", left_axis)):
        ankle = k[f"{side}_ankle"]
        for joint, offset in ((f"{side}_heel", HEEL_OFFSET_CM), (f"{side}_toe", TOE_OFFSET_CM)):
            out[:, idx[joint]] = ankle + offset[0] * forward + offset[1] * up + offset[2] * inward
    return out


def load_aist_sequence(pkl_path: Path, music_dir: Path) -> RawSequence:
    name = pkl_path.stem
    try:
        with pkl_path.open("rb") as stream:
            raw = pickle.load(stream)
    except (OSError, pickle.UnpicklingError, EOFError) as err:
        raise SkippedSequence(name, f"cannot read {pkl_path.name} ({err})") from err
    key = "keypoints3d_optim" if "keypoints3d_optim" in raw else "keypoints3d" if "keypoints3d" in raw else None
    if key is None:
        raise SkippedSequence(name, "pkl has neither keypoints3d_optim nor keypoints3d")
    keypoints = np.asarray(raw[key], dtype=np.float64)
    if keypoints.ndim != 3 or keypoints.shape[1:] != (17, 3):
        raise SkippedSequence(name, f"{key} must be (N, 17, 3), got {keypoints.shape}")
    check_finite(name, keypoints)
    audio = music_dir / f"{music_id(name)}.wav"
    if not audio.is_file():
        raise SkippedSequence(name, f"missing song {audio.name} in {music_dir}")
    return RawSequence(name=name, genre=genre_of(name), positions_cm=coco17_to_canonical(keypoints),
                       fps=AIST_FPS, audio_path=audio, song_offset_seconds=0.0)


def _names(path: Path) -> list[str]:
    return [line.strip() for line in path.read_text().splitlines() if line.strip()] if path.is_file() else []


def official_splits(root: Path) -> dict[str, list[str]]:
    """{"train"|"val"|"test": names} from splits/crossmodal_*.txt minus ignore_list.txt."""
    ignored = set(_names(root / "ignore_list.txt"))
    splits = {}
    for split in SPLIT_NAMES:
        path = root / "splits" / f"crossmodal_{split}.txt"
        if not path.is_file():
            raise FileNotFoundError(f"AIST++ split file missing: {path}")
        splits[split] = sorted(n for n in _names(path) if n not in ignored)
    return splits


def find_sequences(root: Path) -> list[Path]:
    folder = root / "keypoints3d"
    if not folder.is_dir():
        raise FileNotFoundError(f"AIST++ keypoints3d folder not found: {folder}")
    return sorted(folder.glob("*.pkl"))


def is_aist_root(root: Path) -> bool:
    return (root / "keypoints3d").is_dir()
