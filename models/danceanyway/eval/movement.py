"""Does the dance move like the dancers? Speed, jitter, travel and knee bend, per genre.

Issue 16's movement goals, each a ratio generated / ground truth on the same songs:
- joint speed: the root-relative mean joint speed, |q[t+1] − q[t]| · fps with
  q = p − p_root (the root is the waist, joint 2, itself left out), averaged over the
  other 22 joints and all frames; goal 0.8–1.25×. Turning on the spot counts (the joints
  move around the root); travelling does not (that is the root's own speed below).
- acceleration: the root-relative mean joint acceleration, |q[t+1] − 2q[t] + q[t−1]| ·
  fps², averaged the same way; goal at most 1.5×, so that more speed does not come from
  jitter.
- root speed: the root's horizontal speed |Δ(x, z)| · fps averaged over frames; goal at
  least 0.75× (the dancers travel across the floor).
- knee-bend range: bend = 1 − cos(thigh, shin), thigh = knee − hip, shin = ankle − knee
  (0 straight, 1 at a right angle), both legs' frames pooled; range = its 95th minus its
  5th percentile (how far the knees flex and straighten again, robust to a few bad
  frames); goal within 25 % of the data's (0.75–1.25×).
- per joint group, the root-relative mean speed of its joints (knees, ankles, feet =
  heels and toes, hips, arms = shoulders, elbows, wrists, hands and forearm markers,
  head), as in MOTION-QUALITY.md; held to the joint-speed band 0.8–1.25× as well, so a
  dance that moves its arms enough but not its legs shows where it lacks.

Frames of all songs of one genre are pooled (a long song weighs more), the genre read
from the sequence name DANCE_<G>_<n> (C cha-cha, R rumba, T tango, W waltz) or else the
sequence's own genre; "all" pools every song. Positions are world joint positions
(T, 23, 3), metres, Y up, at the table's frame rate, generated and real alike.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from ..data.skeleton import NUM_JOINTS, ROOT_JOINT
from .features import MOTION_FPS, UP_AXIS, joint_index

GENRE_CODES = {"C": "cha-cha", "R": "rumba", "T": "tango", "W": "waltz"}
JOINT_GROUPS: dict[str, tuple[str, ...]] = {
    "knees": ("left_knee", "right_knee"),
    "ankles": ("left_ankle", "right_ankle"),
    "feet": ("left_heel", "left_toe", "right_heel", "right_toe"),
    "hips": ("left_hip", "right_hip"),
    "arms": ("left_shoulder", "left_elbow", "left_wrist", "left_hand", "left_hand_extra",
             "right_shoulder", "right_elbow", "right_wrist", "right_hand", "right_hand_extra"),
    "head": ("head_a", "head_b"),
}
LEGS = (("left_hip", "left_knee", "left_ankle"), ("right_hip", "right_knee", "right_ankle"))
ALL = "all"


@dataclass(frozen=True)
class MovementGoals:
    speed_band: tuple[float, float] = (0.8, 1.25)  # joint speed and every group's speed
    accel_max: float = 1.5
    root_speed_min: float = 0.75
    knee_range_tolerance: float = 0.25  # |ratio − 1| at most this
    knee_percentiles: tuple[float, float] = (5.0, 95.0)
    fps: float = MOTION_FPS

    def passes(self, measure: str, ratio: float | None) -> bool:
        if ratio is None or not np.isfinite(ratio):
            return False
        if measure == "acceleration":
            return ratio <= self.accel_max
        if measure == "rootSpeed":
            return ratio >= self.root_speed_min
        if measure == "kneeRange":
            return abs(ratio - 1.0) <= self.knee_range_tolerance
        low, high = self.speed_band
        return low <= ratio <= high

    def describe(self) -> dict[str, str]:
        low, high = self.speed_band
        return {"jointSpeed": f"{low}–{high}×", "acceleration": f"≤ {self.accel_max}×",
                "rootSpeed": f"≥ {self.root_speed_min}×",
                "kneeRange": f"{1 - self.knee_range_tolerance:g}–{1 + self.knee_range_tolerance:g}×",
                **{g: f"{low}–{high}×" for g in JOINT_GROUPS}}


CORE_MEASURES = ("jointSpeed", "acceleration", "rootSpeed", "kneeRange")  # the item 1
MEASURES = CORE_MEASURES + tuple(JOINT_GROUPS)


def genre_of(name: str, fallback: str = "") -> str:
    """DANCE_C_2 → cha-cha; a name without the pattern → the sequence's genre, else "all"."""
    match = re.match(r"^DANCE_([A-Z])_\d+", name)
    if match and match.group(1) in GENRE_CODES:
        return GENRE_CODES[match.group(1)]
    return fallback or ALL


def knee_bend(positions: np.ndarray) -> np.ndarray:
    """(T, 23, 3) → (T, 2) 1 − cos(thigh, shin) of the left and right leg."""
    bends = []
    for hip, knee, ankle in LEGS:
        thigh = positions[:, joint_index(knee)] - positions[:, joint_index(hip)]
        shin = positions[:, joint_index(ankle)] - positions[:, joint_index(knee)]
        norms = np.linalg.norm(thigh, axis=-1) * np.linalg.norm(shin, axis=-1)
        cos = np.einsum("td,td->t", thigh, shin) / np.maximum(norms, 1e-12)
        bends.append(1.0 - np.clip(cos, -1.0, 1.0))
    return np.stack(bends, axis=1)


@dataclass
class FrameSeries:
    """Per-frame measures of one or more motions, concatenated so that pooling weighs frames."""

    joint_speed: np.ndarray  # (N, 23) root-relative speed of every joint, m/s (root column 0)
    acceleration: np.ndarray  # (M, 23) root-relative acceleration, m/s²
    root_speed: np.ndarray  # (N,) horizontal root speed, m/s
    knee_bend: np.ndarray  # (K, 2)

    @staticmethod
    def of(positions: np.ndarray, fps: float = MOTION_FPS) -> FrameSeries:
        if positions.ndim != 3 or positions.shape[0] < 3 or positions.shape[2] != 3:
            raise ValueError(f"movement measures need (T >= 3, 23, 3) positions, got {positions.shape}")
        pos = positions.astype(np.float64)
        rel = pos - pos[:, ROOT_JOINT : ROOT_JOINT + 1]
        speed = np.linalg.norm(np.diff(rel, axis=0), axis=-1) * fps
        accel = np.linalg.norm(rel[2:] - 2.0 * rel[1:-1] + rel[:-2], axis=-1) * fps**2
        flat = [a for a in range(3) if a != UP_AXIS]
        root = np.linalg.norm(np.diff(pos[:, ROOT_JOINT][:, flat], axis=0), axis=-1) * fps
        return FrameSeries(speed, accel, root, knee_bend(pos))

    @staticmethod
    def pool(series: list[FrameSeries]) -> FrameSeries:
        return FrameSeries(*(np.concatenate([getattr(s, f) for s in series])
                             for f in ("joint_speed", "acceleration", "root_speed", "knee_bend")))


def measures(series: FrameSeries, goals: MovementGoals = MovementGoals()) -> dict[str, float]:
    """The pooled values: speeds m/s, acceleration m/s², knee bend percentiles and their range."""
    others = [j for j in range(NUM_JOINTS) if j != ROOT_JOINT]
    low, high = np.percentile(series.knee_bend.ravel(), goals.knee_percentiles)
    out = {
        "jointSpeed": float(series.joint_speed[:, others].mean()),
        "acceleration": float(series.acceleration[:, others].mean()),
        "rootSpeed": float(series.root_speed.mean()),
        "kneeRange": float(high - low),
        "kneeBendLow": float(low), "kneeBendHigh": float(high),
        "kneeBendMean": float(series.knee_bend.mean()),
    }
    for group, names in JOINT_GROUPS.items():
        out[group] = float(series.joint_speed[:, [joint_index(n) for n in names]].mean())
    return out


def _ratio(generated: float, truth: float) -> float | None:
    """None where the ground truth does not move (float noise of a still joint is ~1e-9)."""
    return generated / truth if truth > 1e-6 else None


def compare(names: list[str], genres: list[str], truth: list[np.ndarray], generated: list[np.ndarray],
            goals: MovementGoals = MovementGoals()) -> list[dict]:
    """Per genre (in GENRE_CODES order, then others; then "all" when there are several):
    the pooled values of both, the ratios generated / truth and each ratio's pass/fail."""
    if not (len(names) == len(genres) == len(truth) == len(generated)) or not names:
        raise ValueError(f"movement: {len(names)} names, {len(genres)} genres, {len(truth)} true and "
                         f"{len(generated)} generated motions; need the same non-zero number of each")
    true_series = [FrameSeries.of(m, goals.fps) for m in truth]
    gen_series = [FrameSeries.of(m, goals.fps) for m in generated]
    known = list(GENRE_CODES.values())
    order = [g for g in known if g in genres] + sorted({g for g in genres if g not in known})
    groups = [(g, [i for i, x in enumerate(genres) if x == g]) for g in order]
    if len(order) > 1:
        groups.append((ALL, list(range(len(names)))))
    rows = []
    for genre, idx in groups:
        t = measures(FrameSeries.pool([true_series[i] for i in idx]), goals)
        g = measures(FrameSeries.pool([gen_series[i] for i in idx]), goals)
        ratios = {m: _ratio(g[m], t[m]) for m in MEASURES}
        passed = {m: goals.passes(m, ratios[m]) for m in MEASURES}
        rows.append({"genre": genre, "songs": [names[i] for i in idx],
                     "seconds": float(sum(truth[i].shape[0] for i in idx) / goals.fps),
                     "truth": t, "generated": g, "ratios": ratios, "pass": passed,
                     "corePass": all(passed[m] for m in CORE_MEASURES)})
    return rows


def compare_models(names: list[str], genres: list[str], truth: list[np.ndarray],
                   dances: dict[str, list[np.ndarray]], goals: MovementGoals = MovementGoals()) -> dict:
    """compare() for every model's dances (variant → motions), with the goals and measure order."""
    return {"goals": goals.describe(), "measures": list(MEASURES),
            "models": {variant: compare(names, genres, truth, d, goals) for variant, d in dances.items()}}
