"""Measurements the build writes into its report: bone-length spread and the side check."""
from __future__ import annotations

import numpy as np

from .skeleton import BONE_CHILDREN, JOINT_NAMES, PARENTS, bone_lengths

UP = np.array([0.0, 1.0, 0.0])
J = {name: i for i, name in enumerate(JOINT_NAMES)}


def bone_name(bone: int) -> str:
    child = BONE_CHILDREN[bone]
    return f"{JOINT_NAMES[PARENTS[child]]}→{JOINT_NAMES[child]}"


def bone_length_stats(positions_per_sequence: list[np.ndarray]) -> dict:
    """Per bone: frame-pooled mean length, mean within-sequence std, std of sequence means.

    positions_per_sequence: (N_i, 23, 3) arrays in metres.
    """
    per_seq = [bone_lengths(p) for p in positions_per_sequence]  # (N_i, 22)
    pooled = np.concatenate(per_seq)
    seq_means = np.stack([x.mean(axis=0) for x in per_seq])
    within = np.stack([x.std(axis=0) for x in per_seq]).mean(axis=0)
    mean = pooled.mean(axis=0)
    return {
        "meanMetres": mean,
        "bones": [{"bone": bone_name(b), "meanM": round(float(mean[b]), 4),
                   "withinSeqStdM": round(float(within[b]), 4),
                   "acrossSeqStdM": round(float(seq_means[:, b].std()), 4),
                   "cvPercent": round(float(100 * within[b] / mean[b]), 1)}
                  for b in range(len(BONE_CHILDREN))],
    }


def _horizontal_unit(v: np.ndarray) -> np.ndarray:
    v = v.copy()
    v[..., 1] = 0.0
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-9)


def facing(positions: np.ndarray) -> np.ndarray:
    """Horizontal body forward (N, 3): (left shoulder − right shoulder) × up."""
    return _horizontal_unit(np.cross(positions[:, J["left_shoulder"]] - positions[:, J["right_shoulder"]], UP))


def side_check(positions: np.ndarray) -> dict:
    """How often the anatomy agrees with the side names, for one (N, 23, 3) sequence.

    toeForward: heel→toe points along the facing the shoulder names imply (a
    swapped naming gives ≈ 0). kneeForward: knees bend towards that facing.
    hipsAgree: the hip line gives the same facing as the shoulder line.
    headLeftCm: how far head_b sits to the anatomical left of head_a.
    """
    fwd = facing(positions)
    toe = np.concatenate([_horizontal_unit(positions[:, J[f"{s}_toe"]] - positions[:, J[f"{s}_heel"]])
                          for s in ("left", "right")])
    toe_forward = (toe * np.concatenate([fwd, fwd])).sum(axis=-1)
    knees = []
    for side in ("left", "right"):
        hip, knee, ankle = (positions[:, J[f"{side}_{p}"]] for p in ("hip", "knee", "ankle"))
        line = ankle - hip
        t = ((knee - hip) * line).sum(-1) / np.maximum((line * line).sum(-1), 1e-12)
        knees.append(_horizontal_unit(knee - (hip + t[:, None] * line)))
    knee_forward = (np.concatenate(knees) * np.concatenate([fwd, fwd])).sum(axis=-1)
    hips = _horizontal_unit(np.cross(positions[:, J["left_hip"]] - positions[:, J["right_hip"]], UP))
    left_axis = _horizontal_unit(positions[:, J["left_shoulder"]] - positions[:, J["right_shoulder"]])
    head = positions[:, J["head_b"]] - positions[:, J["head_a"]]
    return {"toeForward": round(float((toe_forward > 0).mean()), 4),
            "toeCosine": round(float(toe_forward.mean()), 3),
            "kneeForward": round(float((knee_forward > 0).mean()), 4),
            "hipsAgree": round(float(((hips * fwd).sum(-1) > 0).mean()), 4),
            "headLeftCm": round(float(100 * (head * left_axis).sum(-1).mean()), 2)}


def side_verdict(checks: dict[str, dict]) -> dict:
    """Summary over sequences: the naming holds when every sequence's toes point forward."""
    toe = np.array([c["toeForward"] for c in checks.values()]) if checks else np.zeros(0)
    knee = np.array([c["kneeForward"] for c in checks.values()]) if checks else np.zeros(0)
    head = np.array([c["headLeftCm"] for c in checks.values()]) if checks else np.zeros(0)
    ok = bool(len(toe)) and bool((toe > 0.75).all())
    return {"sequences": len(toe), "toeForwardMin": float(toe.min()) if len(toe) else None,
            "toeForwardMean": round(float(toe.mean()), 4) if len(toe) else None,
            "kneeForwardMean": round(float(knee.mean()), 4) if len(knee) else None,
            "headLeftCmMean": round(float(head.mean()), 2) if len(head) else None,
            "namingConfirmed": ok}
