"""Feet the shape of a human foot: the engine's twin of web/motion/foot-shape.ts.

The networks predict every bone's direction on its own, so nothing keeps the three foot
markers (ankle, heel, toe) a rigid foot. On val the shipped networks fold it: the angle
between ankle→heel and heel→toe, 104–150° in the capture (0.5th–99.5th percentile of the
train split), is below 104° in 32–52 % of generated frames and down to 20°, a foot
stretched into a stick that points at the floor, so that with its tip on the floor the
whole dancer stands 10–17 cm too high on straight legs (both ankles more than 20 cm above
their own feet in 18–33 % of frames; never in the capture).

`shape_feet` puts each foot back inside the capture's range, after RPS and before the
trajectory network (which was trained on real feet):
1. the foot angle is clamped to `foot_angle_deg`, keeping the plane of the two bones and
   the direction from ankle to toe (the foot's reach), so the foot keeps where it points;
2. the angle between the shin (knee→ankle) and the sole (heel→toe), at least
   `min_shin_sole_deg` in the capture (an ankle bends only so far), is raised to it by
   turning the whole foot about the ankle, away from the shin.
A foot already inside both ranges is left exactly as it is. The ranges are measured on
the train split at export and written to spec.json (`footShape`, `export --foot-shape`);
a spec without it (the paper's configuration, and the shipped set: MODEL_CARD.md "Foot
shape" says what it buys and costs) leaves the feet as predicted.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Sequence

import numpy as np

PERCENTILES = (0.5, 99.5)
SIDES = ("left", "right")
_EPS = 1e-6


@dataclass(frozen=True)
class FootShape:
    foot_angle_deg: tuple[float, float]  # between ankle→heel and heel→toe
    min_shin_sole_deg: float  # between knee→ankle and heel→toe

    def to_dict(self, source: str) -> dict:
        return {"footAngleDeg": [round(self.foot_angle_deg[0], 2), round(self.foot_angle_deg[1], 2)],
                "minShinSoleDeg": round(self.min_shin_sole_deg, 2),
                "percentiles": list(PERCENTILES), "source": source}

    @staticmethod
    def from_spec(spec: dict) -> "FootShape | None":
        raw = spec.get("footShape")
        if raw is None:
            return None
        lo, hi = (float(x) for x in raw["footAngleDeg"])
        if not 0.0 < lo <= hi < 180.0:
            raise ValueError(f"spec.json footShape.footAngleDeg: expected 0 < min <= max < 180, got {raw['footAngleDeg']}")
        return FootShape((lo, hi), float(raw["minShinSoleDeg"]))


@dataclass(frozen=True)
class FootBones:
    """Bone indices (shin, ankle→heel, heel→toe) and the two foot bone lengths of one foot."""

    shin: int
    heel: int
    toe: int
    heel_length_m: float
    toe_length_m: float


def foot_bones(joints: Sequence[str], bone_children: Sequence[int], bone_lengths: Sequence[float]) -> list[FootBones]:
    """Both feet's bones from a spec's (or skeleton's) joint names, bone children and lengths."""
    def bone(name: str) -> int:
        if name not in joints:
            raise ValueError(f"skeleton: no joint {name!r}, so the feet cannot be shaped")
        return list(bone_children).index(list(joints).index(name))
    feet = []
    for side in SIDES:
        heel, toe = bone(f"{side}_heel"), bone(f"{side}_toe")
        feet.append(FootBones(bone(f"{side}_ankle"), heel, toe, float(bone_lengths[heel]), float(bone_lengths[toe])))
    return feet


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), _EPS)


def angle_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Degrees between vectors a and b along the last axis (the foot angle between ankle→heel
    and heel→toe, the shin–sole angle); floor.py measures generated feet with it too."""
    return np.degrees(np.arccos(np.clip((_unit(a) * _unit(b)).sum(-1), -1.0, 1.0)))


def measure(poses: Iterable[np.ndarray], feet: list[FootBones]) -> FootShape:
    """The capture's ranges over sequences of unit-bone poses (T, bones, 3)."""
    angles, flex = [], []
    for p in poses:
        for f in feet:
            angles.append(angle_deg(p[:, f.heel], p[:, f.toe]))
            flex.append(angle_deg(p[:, f.shin], p[:, f.toe]))
    a, s = np.concatenate(angles), np.concatenate(flex)
    lo, hi = np.percentile(a, PERCENTILES)
    return FootShape((float(lo), float(hi)), float(np.percentile(s, PERCENTILES[0])))


def _rotate(v: np.ndarray, axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rodrigues: v (N, 3) about unit axes (N, 3) by angles (N,) radians."""
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    return v * c + np.cross(axis, v) * s + axis * (axis * v).sum(-1, keepdims=True) * (1.0 - c)


def shape_feet(poses: np.ndarray, feet: list[FootBones], shape: FootShape) -> np.ndarray:
    """(T, bones, 3) unit bone vectors → the same with both feet inside `shape` (a copy)."""
    out = np.array(poses, dtype=np.float64, copy=True)
    lo, hi = np.radians(shape.foot_angle_deg[0]), np.radians(shape.foot_angle_deg[1])
    min_flex = np.radians(shape.min_shin_sole_deg)
    for f in feet:
        u, v, shin = _unit(out[:, f.heel]), _unit(out[:, f.toe]), _unit(out[:, f.shin])
        l1, l2 = f.heel_length_m, f.toe_length_m
        # 1. The foot's own angle, in the plane of its two bones, around its reach.
        angle = np.arccos(np.clip((u * v).sum(-1), -1.0, 1.0))
        target = np.clip(angle, lo, hi)
        fold = np.flatnonzero(target != angle)
        if len(fold):
            uf, vf, sf, t = u[fold], v[fold], shin[fold], target[fold]
            reach = _unit(l1 * uf + l2 * vf)
            normal = np.cross(uf, vf)
            flat = np.linalg.norm(normal, axis=-1) < 1e-3  # the bones (nearly) in line: the shin's plane
            normal[flat] = np.cross(reach[flat], sf[flat])
            normal = _unit(normal)
            side = np.cross(normal, reach)
            sign = np.where((uf * side).sum(-1) >= 0.0, 1.0, -1.0)
            length = np.sqrt(l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * np.cos(t))
            cos_b = np.clip((l1 + l2 * np.cos(t)) / length, -1.0, 1.0)
            sin_b = np.sqrt(1.0 - cos_b * cos_b)
            u[fold] = cos_b[:, None] * reach + (sign * sin_b)[:, None] * side
            v[fold] = _unit(length[:, None] * reach - l1 * u[fold])
        # 2. The ankle's bend: the sole turned away from the shin, the foot kept rigid.
        flex = np.arccos(np.clip((shin * v).sum(-1), -1.0, 1.0))
        bent = np.flatnonzero(flex < min_flex)
        if len(bent):
            axis = np.cross(shin[bent], v[bent])
            thin = np.linalg.norm(axis, axis=-1) < 1e-3  # sole along the shin: turn about the foot's normal
            axis[thin] = np.cross(u[bent][thin], v[bent][thin])
            thin = np.linalg.norm(axis, axis=-1) < 1e-3
            axis[thin] = np.array([1.0, 0.0, 0.0])
            axis = _unit(axis)
            turn = min_flex - flex[bent]
            u[bent] = _rotate(u[bent], axis, turn)
            v[bent] = _rotate(v[bent], axis, turn)
        changed = np.union1d(fold, bent)
        out[changed, f.heel], out[changed, f.toe] = u[changed], v[changed]
    return out.astype(poses.dtype)
