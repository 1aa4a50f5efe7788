"""The canonical 23-joint skeleton (Dance with Melody order) and pose conversions.

Joint names and sides follow docs/ARCHITECTURE.md ("Canonical skeleton"). The
choices below were measured on the 43 shared Dance with Melody sequences
(25 fps, every frame; "CV" = within-sequence std / mean of a joint distance,
averaged over sequences):

Parents of the points the drawing code leaves open, most rigid plausible parent:
- head_a (0), head_b (1): spine 2 (CV 3.2 % / 2.7 %, 47.9 / 48.8 cm) beats
  each other (0–1: 12.7 %) and the shoulders (10–15 %). Both hang from the root.
- left_hand_extra (21): left_elbow 13 (CV 4.1 %, 12.0 cm) beats left_wrist 14
  (14.9 %) and left_hand 15 (9.2 %); right_hand_extra (22): right_elbow 4
  (6.0 %, 27.9 cm) beats right_wrist 5 (14.2 %) and right_hand 6 (16.5 %).
  The arm points are forearm markers and not symmetric between the sides
  (projected on elbow→hand: 5 at 0.44, 22 at 1.09; 14 at 0.64, 21 at 0.45).
- Feet: heel←ankle, toe←heel (heel–toe CV 5.0 %, the most rigid foot link).
  Hanging the toe from the ankle and the heel from the toe is marginally more
  rigid in total (29.7 % vs 33.2 % summed over both feet) but breaks the
  "parent index < child index" order that index-order FK relies on.

Left/right (anatomical, not the dataset's labels): the toe direction
(heel→toe, horizontal) agrees with (p12 − p3) × up in 92.4–99.5 % of frames
in every sequence (mean 96.5 %, mean cosine 0.80); hips give the same facing as
the shoulders in 100 % of frames; knees bend towards that facing in 90 % of
frames on average. So in the data's right-handed Y-up frame 3–11 is the right
chain. The head points are ear-level: head_b is 9.7–10.4 cm to the anatomical
left of head_a in every cha-cha and rumba sequence (less in waltz, where the
head is turned), so mirroring swaps them too (they keep their neutral names).

The build recomputes these checks on the data it uses and writes them into
report.json ("leftRightCheck", "boneLengths").
"""
from __future__ import annotations

import numpy as np

JOINT_NAMES: tuple[str, ...] = (
    "head_a", "head_b", "spine",
    "right_shoulder", "right_elbow", "right_wrist", "right_hand",
    "right_hip", "right_knee", "right_ankle", "right_heel", "right_toe",
    "left_shoulder", "left_elbow", "left_wrist", "left_hand",
    "left_hip", "left_knee", "left_ankle", "left_heel", "left_toe",
    "left_hand_extra", "right_hand_extra",
)
ROOT_JOINT = 2
PARENTS: tuple[int, ...] = (
    2, 2, -1,
    2, 3, 4, 5,
    2, 7, 8, 9, 10,
    2, 12, 13, 14,
    2, 16, 17, 18, 19,
    13, 4,
)
# (left, right) joint pairs swapped by mirroring; (head_b, head_a) see the module doc.
LEFT_RIGHT: tuple[tuple[int, int], ...] = (
    (12, 3), (13, 4), (14, 5), (15, 6), (16, 7), (17, 8), (18, 9), (19, 10), (20, 11),
    (21, 22), (1, 0),
)
# Mean bone lengths (m) over every frame of the 38 paired sequences, bone order =
# BONE_CHILDREN. Each build measures its own data and writes them to skeleton.json;
# these are for code that has no build at hand.
REFERENCE_BONE_LENGTHS_M: tuple[float, ...] = (
    0.48177, 0.48938, 0.33786, 0.29839, 0.11675, 0.14352, 0.18661, 0.47418, 0.33006, 0.1196, 0.21326,
    0.34837, 0.29189, 0.17017, 0.1214, 0.18815, 0.48518, 0.33545, 0.12266, 0.22493, 0.11961, 0.27574,
)
NUM_JOINTS = len(JOINT_NAMES)
BONE_CHILDREN: tuple[int, ...] = tuple(j for j, p in enumerate(PARENTS) if p >= 0)
NUM_BONES = len(BONE_CHILDREN)
# World axis negated by mirroring: X, fixed and body-independent (the dancers face
# every way: mean |forward·X| = 0.63 = mean |forward·Z|), applied to the root path too.
MIRROR_AXIS = 0


def mirror_permutation() -> np.ndarray:
    """Joint index permutation that swaps the left/right pairs, (23,) int."""
    perm = np.arange(NUM_JOINTS)
    for left, right in LEFT_RIGHT:
        perm[left], perm[right] = right, left
    return perm


def mirror_positions(positions: np.ndarray) -> np.ndarray:
    """Mirror (..., 23, 3) positions about the world Y-Z plane and swap sides."""
    mirrored = positions[..., mirror_permutation(), :].copy()
    mirrored[..., MIRROR_AXIS] *= -1.0
    return mirrored


def bone_vectors(positions: np.ndarray) -> np.ndarray:
    """(..., 23, 3) joint positions → (..., 22, 3) child − parent vectors (unnormalized)."""
    children = np.asarray(BONE_CHILDREN)
    parents = np.asarray([PARENTS[c] for c in BONE_CHILDREN])
    return positions[..., children, :] - positions[..., parents, :]


def unit_bones(positions: np.ndarray, min_length: float = 1e-6) -> np.ndarray:
    """Unit bone vectors (..., 22, 3); raises ValueError on a zero-length bone."""
    vectors = bone_vectors(positions)
    lengths = np.linalg.norm(vectors, axis=-1, keepdims=True)
    if (lengths < min_length).any():
        bone = int(np.argwhere(lengths[..., 0] < min_length)[0][-1])
        raise ValueError(f"zero-length bone {JOINT_NAMES[PARENTS[BONE_CHILDREN[bone]]]}→"
                         f"{JOINT_NAMES[BONE_CHILDREN[bone]]}")
    return vectors / lengths


def bone_lengths(positions: np.ndarray) -> np.ndarray:
    """Per-frame bone lengths (..., 22) in the positions' unit."""
    return np.linalg.norm(bone_vectors(positions), axis=-1)


def forward_kinematics(bones: np.ndarray, lengths: np.ndarray, root: np.ndarray) -> np.ndarray:
    """Rebuild (..., 23, 3) positions from unit bones (..., 22, 3), lengths (22,), root (..., 3)."""
    positions = np.zeros(bones.shape[:-2] + (NUM_JOINTS, 3), dtype=bones.dtype)
    positions[..., ROOT_JOINT, :] = root
    for b, child in enumerate(BONE_CHILDREN):  # parent index < child index unless it is the root
        positions[..., child, :] = positions[..., PARENTS[child], :] + bones[..., b, :] * lengths[b]
    return positions


def skeleton_dict(mean_bone_lengths_m: np.ndarray) -> dict:
    """skeleton.json content (ARCHITECTURE.md "Training windows")."""
    if mean_bone_lengths_m.shape != (NUM_BONES,):
        raise ValueError(f"bone lengths: expected shape ({NUM_BONES},), got {mean_bone_lengths_m.shape}")
    return {
        "names": list(JOINT_NAMES),
        "parents": list(PARENTS),
        "root": ROOT_JOINT,
        "boneChildren": list(BONE_CHILDREN),
        "boneLengths": [round(float(x), 5) for x in mean_bone_lengths_m],
        "leftRight": [list(pair) for pair in LEFT_RIGHT],
        "units": "metres",
        "up": "+Y",
        "mirrorAxis": "X",
    }
