"""The skeleton as the networks see it: joint graph, body-part graph, leg bones.

Everything is derived from joint names and the parent list (ARCHITECTURE.md,
"Canonical skeleton"), so no index is hard-coded here. A pose is the unit bone
vectors, one per non-root joint in joint-index order (`bone_children`).
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

BODY_PARTS = ("torso", "head", "right_arm", "left_arm", "right_leg", "left_leg")
_ARM_WORDS = ("elbow", "wrist", "hand")
_LEG_WORDS = ("knee", "ankle", "heel", "toe")


@dataclass(frozen=True)
class Skeleton:
    """Joint names and parents (-1 for the root); bone lengths only for export."""

    names: tuple[str, ...]
    parents: tuple[int, ...]
    bone_lengths: tuple[float, ...] = ()
    left_right: tuple[tuple[int, int], ...] = ()

    def __post_init__(self) -> None:
        if len(self.names) != len(self.parents):
            raise ValueError(f"skeleton: {len(self.names)} names but {len(self.parents)} parents")
        if sum(p < 0 for p in self.parents) != 1:
            raise ValueError("skeleton: expected exactly one root (parent -1)")
        if self.bone_lengths and len(self.bone_lengths) != self.num_bones:
            raise ValueError(f"skeleton: {len(self.bone_lengths)} bone lengths, expected {self.num_bones}")

    @property
    def num_joints(self) -> int:
        return len(self.names)

    @property
    def num_bones(self) -> int:
        return len(self.names) - 1

    @property
    def root(self) -> int:
        return self.parents.index(-1)

    @property
    def bone_children(self) -> tuple[int, ...]:
        """Child joint of each bone, in joint-index order (the root has no bone)."""
        return tuple(j for j, p in enumerate(self.parents) if p >= 0)

    def joint(self, name: str) -> int:
        if name not in self.names:
            raise KeyError(f"skeleton: no joint {name!r}; joints are {', '.join(self.names)}")
        return self.names.index(name)

    def bone_of(self, child_name: str) -> int:
        """Index of the bone that ends at the named joint."""
        return self.bone_children.index(self.joint(child_name))

    def leg_bones(self) -> list[tuple[int, int]]:
        """(thigh, shin) bone indices per leg: hip→knee and knee→ankle."""
        return [(self.bone_of(f"{side}_knee"), self.bone_of(f"{side}_ankle")) for side in ("right", "left")]

    def joint_of_bone_map(self) -> list[int]:
        """For each joint, 1 + the index of the bone ending there, or 0 for the root.

        Used to scatter (…, bones, 3) onto joints with a zero row prepended for the root.
        """
        children = self.bone_children
        return [0 if p < 0 else children.index(j) + 1 for j, p in enumerate(self.parents)]

    def body_part(self, joint: int) -> str:
        name = self.names[joint]
        side = "right" if name.startswith("right_") else "left" if name.startswith("left_") else ""
        if name.startswith("head"):
            return "head"
        if side and any(w in name for w in _ARM_WORDS):
            return f"{side}_arm"
        if side and any(w in name for w in _LEG_WORDS):
            return f"{side}_leg"
        return "torso"  # spine, shoulders, hips: the bones that carry the limbs

    def mirror_permutation(self) -> list[int]:
        """Joint permutation that swaps left and right (identity where unpaired)."""
        perm = list(range(self.num_joints))
        for a, b in self.left_right:
            perm[a], perm[b] = b, a
        return perm

    @staticmethod
    def canonical(bone_lengths: tuple[float, ...] = ()) -> "Skeleton":
        """The project's skeleton from danceanyway.data.skeleton (names, parents, sides)."""
        from danceanyway.data import skeleton as canon

        return Skeleton(
            names=tuple(canon.JOINT_NAMES),
            parents=tuple(int(p) for p in canon.PARENTS),
            bone_lengths=tuple(bone_lengths),
            left_right=tuple((int(a), int(b)) for a, b in canon.LEFT_RIGHT),
        )

    @staticmethod
    def from_json(path: str | Path) -> "Skeleton":
        """Read the dataset's skeleton.json (names, parents, boneLengths, leftRight)."""
        raw = json.loads(Path(path).read_text())
        return Skeleton.from_dict(raw)

    @staticmethod
    def from_dict(raw: dict) -> "Skeleton":
        return Skeleton(
            names=tuple(raw["names"]),
            parents=tuple(int(p) for p in raw["parents"]),
            bone_lengths=tuple(float(x) for x in raw.get("boneLengths", ())),
            left_right=tuple((int(a), int(b)) for a, b in raw.get("leftRight", ())),
        )

    def to_dict(self) -> dict:
        return {
            "names": list(self.names),
            "parents": list(self.parents),
            "boneChildren": list(self.bone_children),
            "boneLengths": list(self.bone_lengths),
            "leftRight": [list(p) for p in self.left_right],
        }


def hop_distances(adjacency: np.ndarray, max_hop: int) -> np.ndarray:
    """Shortest-path hop counts (inf beyond max_hop) of an undirected graph."""
    n = adjacency.shape[0]
    dist = np.full((n, n), np.inf)
    reach = [np.linalg.matrix_power(adjacency + np.eye(n), d) > 0 for d in range(max_hop + 1)]
    for d in range(max_hop, -1, -1):
        dist[reach[d]] = d
    return dist


def partitioned_adjacency(edges: list[tuple[int, int]], n: int, center: int, max_hop: int = 2) -> np.ndarray:
    """ST-GCN 'spatial' partitions over neighbours within max_hop: (3, n, n).

    Partition 0 holds neighbours as far from the centre as the node itself (self
    included), 1 the ones closer to the centre, 2 the ones farther. Entry [k, j, i]
    weighs node j's message to node i; every node averages over its neighbours (each
    column sums to 1 over all partitions, as ST-GCN's normalize_digraph).
    """
    adj = np.zeros((n, n))
    for a, b in edges:
        adj[a, b] = adj[b, a] = 1.0
    dist = hop_distances(adj, max_hop)
    within = (dist <= max_hop).astype(np.float64)
    degree = within.sum(axis=0)
    normalized = within / degree[None, :]  # column i divided by deg(i)
    parts = np.zeros((3, n, n))
    for i in range(n):
        for j in range(n):
            if not within[j, i]:
                continue
            dj, di = dist[j, center], dist[i, center]
            k = 0 if dj == di else 1 if dj < di else 2
            parts[k, j, i] = normalized[j, i]
    return parts.astype(np.float32)


def joint_graph(skeleton: Skeleton, max_hop: int = 2) -> np.ndarray:
    """Partitioned joint adjacency (3, J, J)."""
    edges = [(j, p) for j, p in enumerate(skeleton.parents) if p >= 0]
    return partitioned_adjacency(edges, skeleton.num_joints, skeleton.root, max_hop)


def part_pooling(skeleton: Skeleton) -> np.ndarray:
    """(J, P) matrix averaging joint features into the body parts of BODY_PARTS."""
    pool = np.zeros((skeleton.num_joints, len(BODY_PARTS)), dtype=np.float32)
    for j in range(skeleton.num_joints):
        pool[j, BODY_PARTS.index(skeleton.body_part(j))] = 1.0
    counts = pool.sum(axis=0)
    if (counts == 0).any():
        missing = [BODY_PARTS[i] for i in np.flatnonzero(counts == 0)]
        raise ValueError(f"skeleton: no joints for body parts {missing}")
    return pool / counts[None, :]


def part_graph(max_hop: int = 2) -> np.ndarray:
    """Partitioned body-part adjacency (3, P, P): the torso links the head and limbs."""
    edges = [(0, k) for k in range(1, len(BODY_PARTS))]
    return partitioned_adjacency(edges, len(BODY_PARTS), center=0, max_hop=max_hop)
