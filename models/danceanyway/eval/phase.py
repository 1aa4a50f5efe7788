"""Bursts locked to a position in the generation window (issue 16's burst check).

Long songs are generated window by window, a window every `hop` frames, each seeded by
the end of the one before (METHOD.md "Generating a whole song"). A generator that learned
to move at fixed window frames (the RPS discriminator once taught ours frames 65–69; the
per-window moment term frames 35–37) shows it as one phase of the hop that moves much
faster than the rest: frame t ≥ hop sits at phase t mod hop, and the seed and new frames
of every window fall on the same phases.

`window_phase` pools a variant's dances and gives the mean joint speed at every phase, and
the largest over the median. The same measure as tests/unit/generation/shipped-motion.test.ts
(which bounds the shipped set at 2.5×), so a candidate's export can be judged before it is
shipped; `rootRelative` is the same on positions less the root, which isolates RPS from the
trajectory.
"""
from __future__ import annotations

import numpy as np

from ..data.skeleton import ROOT_JOINT

# tests/unit/generation/shipped-motion.test.ts: MAX_PHASE_RATIO
MAX_PHASE_RATIO = 2.5


def _profile(motions: list[np.ndarray], hop: int) -> np.ndarray:
    sums, counts = np.zeros(hop), np.zeros(hop)
    for pos in motions:
        if len(pos) <= hop:
            continue
        speed = np.linalg.norm(np.diff(pos, axis=0), axis=-1).mean(axis=1)  # speed[t-1]: frames t-1 → t
        t = np.arange(hop, len(pos))
        np.add.at(sums, t % hop, speed[t - 1])
        np.add.at(counts, t % hop, 1.0)
    with np.errstate(invalid="ignore"):
        return sums / counts


def _summary(profile: np.ndarray) -> dict:
    if not np.isfinite(profile).all():
        return {"ratio": None, "worstPhase": None, "profile": []}
    typical = float(np.median(profile))
    worst = int(np.argmax(profile))
    return {"ratio": float(profile[worst] / typical) if typical > 0 else None, "worstPhase": worst,
            "profile": [round(float(v), 5) for v in profile]}


def window_phase(motions: list[np.ndarray], hop: int, root_joint: int = ROOT_JOINT) -> dict:
    """Per-phase mean joint speed (m/frame) of world positions (T, J, 3) pooled over the
    dances, its max/median `ratio` and where it peaks; the same of root-relative positions."""
    world = _summary(_profile(motions, hop))
    relative = _summary(_profile([m - m[:, root_joint:root_joint + 1] for m in motions], hop))
    return {"hopFrames": hop, "bound": MAX_PHASE_RATIO, **world,
            "pass": world["ratio"] is not None and world["ratio"] < MAX_PHASE_RATIO,
            "rootRelative": {"ratio": relative["ratio"], "worstPhase": relative["worstPhase"]}}
