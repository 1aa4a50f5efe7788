"""Tests beyond the paper's table (the 2D-dance seed paper's): tempo, seeds, window joins.

(a) Tempo scaling: the same song played `factor` times faster. Its 10 fps feature rows
    are resampled in time with the dataset's low-passed polyphase resampler
    (`data.motion.stretch_time`: factor 1.25 → 0.8 × as many rows) and its beat frames
    move to round(b / factor), so features and beats stay consistent. (The rows are
    resampled as they are: MFCC deltas are not rescaled, as a real time-stretch would
    roughly do.) The dance's motion-beat rate (motion beats per second, the BAS motion
    beats) should scale by the same factor: the "exponent" is the least-squares slope of
    log(rate / rate at 1.0) against log(factor), 1 when the rate scales exactly, 0 when
    the dance ignores the tempo.
(b) Tempo shift: on a song whose tempo jumps at time t_j, the dance's cadence is the
    motion-beat rate 1 / (interval between successive motion beats), stamped at each
    interval's middle. Its levels before and after are the medians over t_j − 8 s …
    t_j − 2 s and t_j + 2 s … t_j + 8 s; the cadence change time is the change point of
    the best two-level least-squares fit of the rates within t_j ± 8 s. It passes when the
    rate moves the tempo's way by at least half the tempo's log-ratio and the change
    point is within `shift_tolerance_s` (2 s) of t_j.
(c) Seeds: one song danced with several noise seeds (same seed-bank entry): the
    diversity of their whole-dance kinetic and geometric features (reference-normalized,
    as Div_k/Div_g) and the BAS of each.
(d) Window joins: pose jump |q_t − q_{t−1}| and velocity jump |q_t − 2q_{t−1} + q_{t−2}|
    (mean over joints, root-relative positions q) at the first kept frame of every
    window after the first (frame 50k + 20: window k starts at 50k and its first 20
    frames are the seed), against the same statistics everywhere else.
(e) 2D keypoints: see camera.py; scored for every row of the table (table.py).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..data.motion import stretch_time
from ..data.skeleton import ROOT_JOINT
from .features import MOTION_FPS, geometric_features, kinetic_features, zero_start
from .generate import Dance, Dancer, GenerationConfig
from .metrics import BeatConfig, beat_align_score, diversity, motion_beats
from .table import Reference


@dataclass(frozen=True)
class ExtrasConfig:
    fps: float = MOTION_FPS
    tempo_factors: tuple[float, ...] = (0.8, 1.0, 1.25)
    shift_level_span_s: float = 8.0
    shift_tolerance_s: float = 2.0
    seeds: int = 5
    noise_seed: int = 0


def stretch_song(audio: np.ndarray, beat_frames: np.ndarray, factor: float) -> tuple[np.ndarray, np.ndarray]:
    """The song played `factor` times faster: resampled feature rows and moved beat frames."""
    stretched = stretch_time(audio, factor)
    beats = np.round(np.asarray(beat_frames) / factor).astype(np.int64)
    return stretched, np.unique(beats[(beats >= 0) & (beats < len(stretched))])


def motion_beat_rate(positions: np.ndarray, fps: float) -> float:
    """Motion beats per second of a whole motion."""
    return len(motion_beats(positions, BeatConfig(fps=fps))) / (positions.shape[0] / fps)


def tempo_scaling(dancer: Dancer, audio: np.ndarray, beat_frames: np.ndarray, cfg: ExtrasConfig,
                  stretch: Callable[[float], tuple[np.ndarray, np.ndarray]] | None = None) -> dict:
    """Motion-beat rate at each tempo factor. stretch(factor) → (features, beat frames) of the
    song played that fast (eval/tempo.py: real time-stretched audio); by default the feature
    rows are resampled (stretch_song). Factor 1 is the song as recorded."""
    rows = []
    for factor in cfg.tempo_factors:
        if factor == 1.0:
            song, beats = audio, np.asarray(beat_frames)
        elif stretch is not None:
            song, beats = stretch(factor)
        else:
            song, beats = stretch_song(audio, beat_frames, factor)
        dance = dancer.dance(song, beats, cfg.noise_seed)
        rows.append({"factor": factor, "frames": int(len(song)),
                     "musicBeatsPerSecond": len(beats) / (len(song) / cfg.fps),
                     "motionBeatsPerSecond": motion_beat_rate(dance.positions, cfg.fps),
                     "bas": beat_align_score(dance.positions, beats, BeatConfig(fps=cfg.fps)) if len(beats) else None})
    unit = next((r for r in rows if r["factor"] == 1.0), rows[0])
    for r in rows:
        r["rateRatio"] = r["motionBeatsPerSecond"] / unit["motionBeatsPerSecond"] if unit["motionBeatsPerSecond"] else None
    usable = [r for r in rows if r["rateRatio"]]
    exponent = None
    if len(usable) >= 2:
        x = np.log([r["factor"] / unit["factor"] for r in usable])
        y = np.log([r["rateRatio"] for r in usable])
        exponent = float(np.sum(x * y) / np.sum(x * x)) if np.sum(x * x) > 0 else None
    return {"rows": rows, "exponent": exponent}


def _step_fit(times: np.ndarray, rates: np.ndarray) -> float | None:
    """Change time of the best two-level fit of rates(times) (least squares), or None."""
    best, best_sse = None, np.inf
    for i in range(2, len(rates) - 1):  # at least two intervals on each side
        left, right = rates[:i], rates[i:]
        sse = np.sum((left - left.mean()) ** 2) + np.sum((right - right.mean()) ** 2)
        if sse < best_sse:
            best, best_sse = float(0.5 * (times[i - 1] + times[i])), float(sse)
    return best


def cadence_change(positions: np.ndarray, jump_s: float, tempo_ratio: float, cfg: ExtrasConfig) -> dict:
    """When does the dance's motion-beat rate change, relative to a tempo jump at jump_s?"""
    fps = cfg.fps
    beats = motion_beats(positions, BeatConfig(fps=fps))
    if len(beats) < 2:
        raise ValueError("tempo shift: the dance has fewer than two motion beats")
    times = 0.5 * (beats[1:] + beats[:-1]) / fps  # each interval stamped at its middle
    rates = fps / np.diff(beats).astype(np.float64)  # motion beats per second
    span, tol = cfg.shift_level_span_s, cfg.shift_tolerance_s
    near = (times >= jump_s - span) & (times <= jump_s + span)
    before = rates[(times >= jump_s - span) & (times < jump_s - tol)]
    after = rates[(times > jump_s + tol) & (times <= jump_s + span)]
    if before.size == 0 or after.size == 0:
        raise ValueError(f"tempo shift: no motion beats between {tol} and {span} s on both sides of the jump at "
                         f"{jump_s:.1f} s (dance of {positions.shape[0] / fps:.1f} s)")
    level_before, level_after = float(np.median(before)), float(np.median(after))
    change_s = _step_fit(times[near], rates[near])
    delay = None if change_s is None else change_s - jump_s
    expected = np.log(tempo_ratio)
    moved = np.log(level_after / level_before)
    # it follows when the rate moves the tempo's way by at least half the tempo's change, in time
    follows = bool(expected != 0 and moved * np.sign(expected) >= 0.5 * abs(expected)
                   and delay is not None and abs(delay) <= tol)
    return {
        "jumpSeconds": jump_s, "tempoRatio": tempo_ratio,
        "motionBeatsPerSecondBefore": level_before, "motionBeatsPerSecondAfter": level_after,
        "rateRatio": level_after / level_before, "changeSeconds": change_s, "delaySeconds": delay,
        "followed": follows,
    }


def seed_diversity(dancer: Dancer, audio: np.ndarray, beat_frames: np.ndarray, reference: Reference,
                   cfg: ExtrasConfig) -> dict:
    """Whole-dance features per seed; diversity normalized as the table's (varying dimensions only)."""
    kin, geo, bas = [], [], []
    for seed in range(cfg.noise_seed, cfg.noise_seed + cfg.seeds):
        positions = zero_start(dancer.dance(audio, beat_frames, seed).positions)
        kin.append(kinetic_features(positions))
        geo.append(geometric_features(positions, reference.scale))
        bas.append(beat_align_score(positions, beat_frames, BeatConfig(fps=cfg.fps)))
    return {"seeds": cfg.seeds,
            "divK": diversity(reference.select("kinetic", np.stack(kin)), reference.ref("kinetic")),
            "divG": diversity(reference.select("geometric", np.stack(geo)), reference.ref("geometric")), "bas": bas,
            "basMean": float(np.mean(bas)), "basMin": float(np.min(bas)), "basMax": float(np.max(bas))}


def frame_jumps(positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Root-relative pose jump (index t = 1 … T−1 → t) and velocity jump (t = 2 … T−1), metres."""
    q = positions - positions[:, ROOT_JOINT : ROOT_JOINT + 1]
    pose_jump = np.full(len(q), np.nan)
    vel_jump = np.full(len(q), np.nan)
    pose_jump[1:] = np.linalg.norm(q[1:] - q[:-1], axis=-1).mean(axis=1)
    vel_jump[2:] = np.linalg.norm(q[2:] - 2 * q[1:-1] + q[:-2], axis=-1).mean(axis=1)
    return pose_jump, vel_jump


def join_discontinuity(dances: list[Dance]) -> dict:
    join_pose, inside_pose, join_vel, inside_vel = [], [], [], []
    for dance in dances:
        pose_jump, vel_jump = frame_jumps(dance.positions)
        frames = len(pose_jump)
        joins = [f for f in dance.joins if 2 <= f < frames]
        pose_inside = np.ones(frames, bool)
        vel_inside = np.ones(frames, bool)
        pose_inside[:1] = vel_inside[:2] = False
        for f in joins:
            pose_inside[f] = False
            vel_inside[f : f + 2] = False  # both second differences that touch the join
        join_pose += list(pose_jump[joins])
        join_vel += list(vel_jump[joins])
        inside_pose += list(pose_jump[pose_inside])
        inside_vel += list(vel_jump[vel_inside])
    if not join_pose:
        return {"joins": 0, "note": "no window join inside the dances (songs shorter than 7 s)"}
    out = {"joins": len(join_pose),
           "poseJumpJoinM": float(np.mean(join_pose)), "poseJumpInsideM": float(np.mean(inside_pose)),
           "velocityJumpJoinM": float(np.mean(join_vel)), "velocityJumpInsideM": float(np.mean(inside_vel))}
    out["poseJumpRatio"] = out["poseJumpJoinM"] / out["poseJumpInsideM"] if out["poseJumpInsideM"] else None
    out["velocityJumpRatio"] = (out["velocityJumpJoinM"] / out["velocityJumpInsideM"]
                                if out["velocityJumpInsideM"] else None)
    return out


def discontinuity(dancer: Dancer, songs: list[tuple[np.ndarray, np.ndarray]], cfg: ExtrasConfig) -> dict:
    result = {}
    for label, conditioning in (("withSeed", True), ("withoutSeed", False)):
        dances = [dancer.dance(audio, beats, cfg.noise_seed + i, GenerationConfig(seed_conditioning=conditioning))
                  for i, (audio, beats) in enumerate(songs)]
        result[label] = join_discontinuity(dances)
    return result
