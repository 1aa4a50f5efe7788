"""The evaluation's extras on the full model (METHOD.md "Metrics", extras (a)–(e)), and the
TS feature runs they and the padding row need; called by eval/run.py.
"""
from __future__ import annotations

import json
import subprocess
import wave
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .extras import cadence_change, discontinuity, frame_jumps, seed_diversity
from .generate import DanceModel
from .sequences import Dataset, Sequence, SongFeatures, load_feature_dir
from .table import Reference
from .tempo import tempo_scaling_songs

if TYPE_CHECKING:
    from .run import RunConfig

REPO = Path(__file__).resolve().parents[3]
SONG_EXTENSIONS = (".mp3", ".wav", ".ogg", ".flac", ".m4a")


def cut_seconds(seq: Sequence, seconds: float | None, fps: float) -> Sequence:
    """The first `seconds` of a sequence (None: all of it)."""
    if seconds is None or seq.frames <= seconds * fps:
        return seq
    n = int(seconds * fps)
    return replace(seq, poses=seq.poses[:n], root=seq.root[:n], audio=seq.audio[:n],
                   beat_frames=seq.beat_frames[seq.beat_frames < n])


def _ts_features(audio: Path, out: Path, log: list[str], what: str) -> SongFeatures | None:
    """Features of `audio` by the TS CLI (`npm run features`), cached in `out`."""
    if not (out / "features.json").is_file():
        cmd = ["npm", "run", "--silent", "features", "--", str(audio), "--out", str(out)]
        try:
            done = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=600)
        except (OSError, subprocess.TimeoutExpired) as err:
            log.append(f"{what} skipped: {' '.join(cmd)} failed ({err})")
            return None
        if done.returncode != 0 or not (out / "features.json").is_file():
            log.append(f"{what} skipped: {' '.join(cmd)} exited {done.returncode}: "
                       f"{(done.stderr or done.stdout).strip()[-300:]}")
            return None
    return load_feature_dir(out)


def silence_row(cfg: "RunConfig", log: list[str]) -> np.ndarray | None:
    """The feature row of 3 s of digital silence (the TS engine's padding), or None (zeros)."""
    folder = cfg.features_cache / "silence-3s"
    wav = folder / "silence.wav"
    if not wav.is_file():
        folder.mkdir(parents=True, exist_ok=True)
        with wave.open(str(wav), "wb") as w:
            w.setnchannels(1)
            w.setsampwidth(2)
            w.setframerate(22050)
            w.writeframes(bytes(2 * 3 * 22050))
    feats = _ts_features(wav, folder / "features", log, "silence padding row (zeros used)")
    return None if feats is None else feats.audio[len(feats.audio) // 2].copy()


def tempo_jump_features(cfg: "RunConfig", log: list[str]) -> tuple[SongFeatures, dict] | None:
    beats_path = cfg.songs / "tempo-jump.beats.json"
    audio = next((cfg.songs / f"tempo-jump{e}" for e in SONG_EXTENSIONS if (cfg.songs / f"tempo-jump{e}").is_file()),
                 None)
    if audio is None or not beats_path.is_file():
        log.append(f"tempo shift skipped: no {cfg.songs}/tempo-jump.<audio> with tempo-jump.beats.json")
        return None
    feats = _ts_features(audio, cfg.features_cache / f"tempo-jump-{int(audio.stat().st_mtime)}", log, "tempo shift")
    if feats is None:
        return None
    return feats, json.loads(beats_path.read_text())


def run_extras(full: DanceModel, test: list[Sequence], reference: Reference, dataset: Dataset,
               cfg: "RunConfig", log: list[str]) -> tuple[dict, list[str]]:
    ex, summary = {}, []
    song = cut_seconds(test[0], cfg.extras_song_seconds, cfg.table.fps)
    scaling = tempo_scaling_songs(full, [cut_seconds(s, cfg.extras_song_seconds, cfg.table.fps) for s in test],
                                  dataset.root, cfg.features_cache.parent / "tempo", cfg.extras)
    ex["tempoScaling"] = scaling
    summary.append(f"(a) tempo scaling, {scaling['stretch']}: motion-beat rate ratio at "
                   + "; ".join(f"{r['song']} ({r['seconds']:.0f} s) " + ", ".join(
                       f"{x['factor']}× → {_num(x['rateRatio'])}" for x in r["rows"]) + f", exponent {_num(r['exponent'])}"
                       for r in scaling["songs"])
                   + f" (1 = scales with the tempo, 0 = ignores it; ≥ 0.7 on {scaling['songsAtLeast0.7']} of "
                   f"{len(scaling['songs'])} songs)")
    jump = tempo_jump_features(cfg, log)
    if jump is None:
        ex["tempoShift"] = {"skipped": log[-1]}
        summary.append(f"(b) tempo shift: {log[-1]}")
    else:
        feats, beats_json = jump
        segments = beats_json.get("bpmSegments") or beats_json.get("segments") or []
        if len(segments) < 2:
            ex["tempoShift"] = {"skipped": "tempo-jump.beats.json has fewer than two bpm segments"}
        else:
            dance = full.dance(feats.audio, feats.beat_frames, cfg.noise_seed)
            shift = cadence_change(dance.positions, float(segments[1]["startSeconds"]),
                                   float(segments[1]["bpm"]) / float(segments[0]["bpm"]), cfg.extras)
            ex["tempoShift"] = {"bpm": [segments[0]["bpm"], segments[1]["bpm"]], **shift}
            summary.append(f"(b) tempo shift {segments[0]['bpm']}→{segments[1]['bpm']} bpm at "
                           f"{shift['jumpSeconds']:.1f} s: motion-beat rate {shift['motionBeatsPerSecondBefore']:.2f}"
                           f"→{shift['motionBeatsPerSecondAfter']:.2f} /s, change at {_num(shift['changeSeconds'])} s "
                           f"(delay {_num(shift['delaySeconds'])} s; {'follows' if shift['followed'] else 'does not follow'}"
                           f" within {cfg.extras.shift_tolerance_s:.0f} s)")
    seeds = seed_diversity(full, song.audio, song.beat_frames, reference, cfg.extras)
    ex["seeds"] = {"song": song.name, **seeds}
    summary.append(f"(c) {seeds['seeds']} noise seeds on {song.name}: Div_k {seeds['divK']:.3f}, Div_g "
                   f"{seeds['divG']:.3f} across seeds; BAS {seeds['basMin']:.3f}–{seeds['basMax']:.3f} "
                   f"(mean {seeds['basMean']:.3f})")
    joins = discontinuity(full, [(s.audio, s.beat_frames) for s in test], cfg.extras)
    truth_jumps = [frame_jumps(s.positions(dataset.bone_lengths_m)) for s in test]
    joins["groundTruthPoseJumpM"] = float(np.nanmean(np.concatenate([p for p, _ in truth_jumps])))
    joins["groundTruthVelocityJumpM"] = float(np.nanmean(np.concatenate([v for _, v in truth_jumps])))
    ex["windowJoins"] = joins
    parts = []
    for label in ("withSeed", "withoutSeed"):
        j = joins[label]
        if j.get("joins"):
            parts.append(f"{label}: pose jump join/inside {j['poseJumpJoinM'] * 100:.2f}/{j['poseJumpInsideM'] * 100:.2f}"
                         f" cm (×{_num(j['poseJumpRatio'])}), velocity jump ×{_num(j['velocityJumpRatio'])}")
    summary.append(f"(d) window joins ({joins['withSeed'].get('joins', 0)} joins): " + "; ".join(parts)
                   + f"; ground truth pose jump {joins['groundTruthPoseJumpM'] * 100:.2f} cm/frame")
    summary.append("(e) 2D keypoints: the 2D columns of the table")
    return ex, summary


def _num(v: object) -> str:
    return "–" if v is None else f"{float(v):.2f}"
