"""`npm run eval`: the paper's Table 1 on our held-out test sequences, baselines and extras.

python -m danceanyway.eval.run [--dataset DIR] [--models public/models]
    [--exports models/eval/ablations] [--out models/eval/results.json (val: results-val.json)]
    [--card models/MODEL_CARD.md] [--figures models/eval/figures | --no-figures] [--quick]
    [--split test|val]

Rows: the test split's ground truth; the full model (public/models); the ablations
−BPS, −RTC, −rand. from <exports>/<variant>/ (a folder named no-bps, no-rtc, no-rand,
or ending in -no-bps etc.); a finished ablation run <runs>/<config>-<variant> without an
export is exported there first (`python -m danceanyway.export --run-name <config>
--rps-run <config>-<variant>`); those not trained are listed as such; the baselines.
Extras (full model): tempo scaling, tempo shift (public/songs/tempo-jump.*), seeds,
window joins; 2D keypoint metrics are columns of the table. Movement per genre of every
model against the ground truth (movement.py); the full model's figures (figures.py), drawn
on the test split (on val only with --figures).
"""
from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import subprocess
import sys
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..data.skeleton import BONE_CHILDREN, JOINT_NAMES
from . import foot_shape as FS
from .baselines import random_training_clips, still_mean_pose, wrong_song_beats
from .extras import ExtrasConfig
from .extras_run import cut_seconds, run_extras, silence_row
from .figures import FigureConfig, write_figures
from .generate import DanceModel, GenerationConfig
from .metrics import BeatConfig
from .floor import floor_summary
from .movement import MovementGoals, compare_models, genre_of
from .report import (
    FIGURES, FIGURES_HEADING, figures_markdown, goal_check, markdown, write_card_section, write_json,
)
from .phase import window_phase
from .sequences import Dataset, Sequence, open_dataset
from .table import Reference, TableConfig, make_reference, score_row

REPO = Path(__file__).resolve().parents[3]
CACHE = Path("~/.cache/danceanyway").expanduser()
ABLATIONS = (("no-bps", "− BPS"), ("no-rtc", "− RTC"), ("no-rand", "− rand."))


@dataclass(frozen=True)
class RunConfig:
    dataset: Path | None = None
    models: Path = REPO / "public" / "models"
    # The ablations' exports, committed beside the results so a fresh clone's eval has them
    # (BPS and trajectory are the full model's: git stores those identical files once).
    exports: Path = REPO / "models" / "eval" / "ablations"
    runs: Path = CACHE / "runs"  # training runs: finished ablation runs not yet exported get exported
    songs: Path = REPO / "public" / "songs"
    features_cache: Path = CACHE / "eval" / "features"
    out: Path = REPO / "models" / "eval" / "results.json"
    card: Path | None = REPO / "models" / "MODEL_CARD.md"  # None: JSON only
    figures: Path | None = REPO / "models" / "eval" / "figures"  # None: no pictures
    threads: int = 2
    noise_seed: int = 0
    max_song_seconds: float | None = None  # cut every test song (quick runs)
    extras_song_seconds: float = 60.0  # length of the song used by tempo scaling and seeds
    run_extras: bool = True
    # "val" scores the validation songs instead, for choosing between trained variants
    # without looking at the test songs; such a run never writes the model card.
    split: str = "test"
    table: TableConfig = field(default_factory=TableConfig)
    extras: ExtrasConfig = field(default_factory=ExtrasConfig)
    figure: FigureConfig = field(default_factory=FigureConfig)
    movement: MovementGoals = field(default_factory=MovementGoals)


def find_variant(exports: Path, variant: str, config: str | None) -> Path | None:
    """<exports>/<variant>, else <exports>/<config>-<variant> (the full model's config), else the newest *-<variant>."""
    if not exports.is_dir():
        return None
    found = [p for p in exports.iterdir() if (p / "spec.json").is_file()
             and (p.name == variant or p.name.endswith("-" + variant))]
    for preferred in (variant, f"{config}-{variant}"):
        match = [p for p in found if p.name == preferred]
        if match:
            return match[0]
    return max(found, key=lambda p: (p / "spec.json").stat().st_mtime) if found else None


def export_ablation(cfg: RunConfig, variant: str, config: str | None, log: list[str]) -> Path | None:
    """Export a finished ablation run (RPS from <config>-<variant>, BPS and trajectory from <config>)."""
    run = f"{config}-{variant}"
    if config is None or not (cfg.runs / run / "rps" / "ckpt.pt").is_file():
        return None
    out = cfg.exports / variant
    cmd = [sys.executable, "-m", "danceanyway.export", "--runs-dir", str(cfg.runs), "--run-name", config,
           "--rps-run", run, "--out", str(out)]
    env = {**os.environ, "PYTHONPATH": str(REPO / "models")}
    try:
        done = subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=1800)
    except (OSError, subprocess.TimeoutExpired) as err:
        log.append(f"{variant}: export of run {run} failed ({err})")
        return None
    if done.returncode != 0 or not (out / "spec.json").is_file():
        log.append(f"{variant}: export of run {run} failed: {(done.stderr or done.stdout).strip()[-300:]}")
        return None
    log.append(f"{variant}: exported run {run} to {out}")
    return out


def model_info(model: DanceModel) -> dict:
    training = model.spec.get("training", {})
    folder = model.folder.resolve()
    shown = folder.relative_to(REPO) if folder.is_relative_to(REPO) else folder
    return {"folder": str(shown), "createdAt": model.spec.get("createdAt"), "training": training,
            "untrained": str(training.get("data", "")).lower() == "untrained"}


def dance_all(model: DanceModel, test: list[Sequence], cfg: RunConfig) -> list[np.ndarray]:
    return [model.dance(s.audio, s.beat_frames, cfg.noise_seed + i, GenerationConfig(seed_index=i)).positions
            for i, s in enumerate(test)]


def model_rows(test: list[Sequence], beats: list[np.ndarray], reference: Reference, cfg: RunConfig,
               silence: np.ndarray | None, bone_lengths_m: np.ndarray,
               log: list[str]) -> tuple[list[dict], dict, DanceModel | None, dict[str, list[np.ndarray]]]:
    """The full model's and the ablations' rows, their infos, the full model and every variant's dances."""
    rows, infos, full, dances = [], {}, None, {}
    has_full = (cfg.models / "spec.json").is_file()
    config = json.loads((cfg.models / "spec.json").read_text()).get("training", {}).get("config") if has_full else None
    candidates = [("full", "DanceAnyWay (full)", cfg.models if has_full else None)]
    candidates += [(v, label, find_variant(cfg.exports, v, config) or export_ablation(cfg, v, config, log))
                   for v, label in ABLATIONS]
    for variant, label, folder in candidates:
        if folder is None:
            failed = next((line for line in log if line.startswith(f"{variant}: export of run")), None)
            note = (f"not exported: no spec.json in {cfg.models}" if variant == "full" else
                    f"run {config}-{variant} could not be exported (run notes)" if failed else
                    f"not trained: `python -m danceanyway.train --ablation {variant}` (run {config}-{variant}; "
                    "this evaluation exports it when finished)")
            rows.append({"name": label, "kind": "model" if variant == "full" else "ablation", "note": note})
            log.append(f"{label}: {note}")
            continue
        started = time.perf_counter()
        model = DanceModel(folder, threads=cfg.threads, beat_poses=variant != "no-bps", silence=silence,
                           bone_lengths_m=bone_lengths_m)
        gap = float(np.abs(model.spec_bone_lengths_m - bone_lengths_m).max())
        if gap > 1e-3:
            log.append(f"{label}: spec.json bone lengths differ from the dataset's by up to {gap * 100:.1f} cm "
                       "(placeholder lengths?); its dances are rebuilt with the dataset's")
        dances[variant] = dance_all(model, test, cfg)
        row = {"name": label, "kind": "model" if variant == "full" else "ablation", "variant": variant,
               **score_row(dances[variant], beats, reference, cfg.table)}
        rows.append(row)
        infos[variant] = {**model_info(model), "hopFrames": model.hop}
        log.append(f"{label}: {folder} scored in {time.perf_counter() - started:.1f} s")
        if variant == "full":
            full = model
    return rows, infos, full, dances


def movement_and_figures(test: list[Sequence], truth: list[np.ndarray], dances: dict[str, list[np.ndarray]],
                         cfg: RunConfig, log: list[str]) -> tuple[dict, list[str]]:
    """Issue 16's movement measures for every scored variant, and the full model's figures."""
    names = [s.name for s in test]
    genres = [genre_of(s.name, s.genre) for s in test]
    movement = compare_models(names, genres, truth, dances, cfg.movement)
    figures: list[str] = []
    if cfg.figures is not None and "full" in dances:
        started = time.perf_counter()
        paths = write_figures(cfg.figures, names, genres, truth, dances["full"], cfg.figure)
        figures = [str(p.resolve().relative_to(REPO)) if p.resolve().is_relative_to(REPO) else str(p.resolve())
                   for p in paths]
        log.append(f"figures: {len(paths)} PNGs in {Path(figures[0]).parent} in {time.perf_counter() - started:.1f} s")
    return movement, figures


def baseline_rows(test: list[Sequence], train: list[Sequence], dataset: Dataset, reference: Reference,
                  cfg: RunConfig) -> list[dict]:
    lengths = [s.frames for s in test]
    truth = [s.positions(dataset.bone_lengths_m) for s in test]
    rng = np.random.default_rng(cfg.noise_seed)
    own = [s.beat_frames for s in test]
    return [
        {"name": "GT motion, wrong song", "kind": "baseline",
         **score_row(truth, wrong_song_beats(test), reference, cfg.table)},
        {"name": "Random training clips", "kind": "baseline",
         **score_row(random_training_clips(lengths, train, dataset.bone_lengths_m, cfg.table.clip_frames, rng),
                     own, reference, cfg.table)},
        {"name": "Still mean pose", "kind": "baseline",
         **score_row(still_mean_pose(lengths, train, dataset.bone_lengths_m), own, reference, cfg.table)},
    ]


def evaluate(cfg: RunConfig) -> dict:
    started = time.perf_counter()
    log: list[str] = []
    dataset = open_dataset(cfg.dataset)
    fps = cfg.table.fps
    test = [cut_seconds(s, cfg.max_song_seconds, fps) for s in dataset.load_split(cfg.split)]
    train = dataset.load_split("train")
    if not test or not train:
        raise ValueError(f"{dataset.root}: the evaluation needs {cfg.split} and train sequences "
                         f"({cfg.split} {len(test)}, train {len(train)})")
    reference = make_reference([s.positions(dataset.bone_lengths_m) for s in train], cfg.table)
    beats = [s.beat_frames for s in test]
    truth = [s.positions(dataset.bone_lengths_m) for s in test]
    rows = [{"name": "Ground truth", "kind": "ground truth", **score_row(truth, beats, reference, cfg.table)}]
    silence = silence_row(cfg, log)
    models, infos, full, dances = model_rows(test, beats, reference, cfg, silence, dataset.bone_lengths_m, log)
    movement, figures = movement_and_figures(test, truth, dances, cfg, log)
    feet = FS.foot_bones(JOINT_NAMES, BONE_CHILDREN, dataset.bone_lengths_m)
    floor = floor_summary(truth, dances, foot_angle_deg=FS.measure((s.poses for s in train), feet).foot_angle_deg)
    phase = {v: window_phase(d, infos[v]["hopFrames"]) for v, d in dances.items()}
    rows += models + baseline_rows(test, train, dataset, reference, cfg)
    extras, summary = ({}, ["skipped (no full model)" if full is None else "skipped (--no-extras)"])
    if full is not None and cfg.run_extras:
        extras, summary = run_extras(full, test, reference, dataset, cfg, log)
    untrained = any(i["untrained"] for i in infos.values())
    results = {
        "version": 1,
        "provenance": {
            "date": dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
            "runtimeSeconds": time.perf_counter() - started, "threads": cfg.threads, "untrained": untrained,
            "models": "; ".join(f"{v}: {i['folder']} (training: {i['training'].get('data')}, config "
                                f"{i['training'].get('config')}, created {i['createdAt']})" for v, i in infos.items())
                      or "none exported",
            "data": f"{dataset.root.name}: {len(test)} {cfg.split} songs, {len(train)} training sequences",
            "silenceRow": "TS features of 3 s of zeros" if silence is not None else "zeros (TS feature CLI failed)",
            "log": log,
        },
        "dataset": {"root": str(dataset.root), "split": cfg.split, "test": [s.name for s in test],
                    "testSeconds": sum(s.frames for s in test) / fps, "trainSequences": len(train),
                    "referenceClips": int(reference.features.kinetic.shape[0]),
                    "constantDimensionsLeftOut": {k: np.flatnonzero(~v).tolist() for k, v in reference.varying.items()}},
        "config": {"clipSeconds": cfg.table.clip_seconds, "fps": fps, "noiseSeed": cfg.noise_seed,
                   "beatSigmaFrames": BeatConfig(fps=fps).align_sigma_frames,
                   "speedSmoothingSigmaFrames": BeatConfig(fps=fps).smoothing_sigma_frames,
                   "cameraDistanceM": cfg.table.camera.distance_m, "maxSongSeconds": cfg.max_song_seconds},
        "models": infos, "table": rows, "goal": goal_check(rows), "movement": movement, "floor": floor,
        "windowPhase": phase, "figures": figures,
        "extras": extras, "extrasSummary": summary,
    }
    return results


def parse_args(argv: list[str] | None = None) -> RunConfig:
    p = argparse.ArgumentParser(prog="python -m danceanyway.eval.run", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    d = RunConfig()
    p.add_argument("--dataset", type=Path, default=None, help="dataset build (default: the latest under ~/.cache)")
    p.add_argument("--models", type=Path, default=d.models)
    p.add_argument("--exports", type=Path, default=d.exports, help="folder of ablation exports")
    p.add_argument("--runs", type=Path, default=d.runs, help="training runs (finished ablations get exported)")
    p.add_argument("--songs", type=Path, default=d.songs)
    p.add_argument("--features-cache", type=Path, default=d.features_cache, help="TS feature folders (silence, tempo-jump)")
    p.add_argument("--out", type=Path, default=None,
                   help=f"results JSON (default {d.out}; with --split val {d.out.with_name('results-val.json')})")
    p.add_argument("--card", type=Path, default=d.card)
    p.add_argument("--no-card", action="store_true", help="write the JSON only")
    p.add_argument("--figures", type=Path, default=None,
                   help=f"folder of the PNG figures (default on the test split: {d.figures}; on val: none)")
    p.add_argument("--no-figures", action="store_true", help="draw no figures")
    p.add_argument("--threads", type=int, default=d.threads)
    p.add_argument("--seed", type=int, default=d.noise_seed)
    p.add_argument("--quick", action="store_true", help="cut songs to 30 s, 3 seeds (a smoke run)")
    p.add_argument("--no-extras", action="store_true")
    p.add_argument("--split", choices=("test", "val"), default=d.split,
                   help="songs to score; val is for choosing between variants and never writes the card")
    a = p.parse_args(argv)
    cfg = RunConfig(dataset=a.dataset, models=a.models, exports=a.exports, runs=a.runs, songs=a.songs,
                    features_cache=a.features_cache,
                    out=a.out or (d.out if a.split == "test" else d.out.with_name("results-val.json")),
                    card=None if a.no_card or a.split != "test" else a.card, threads=a.threads,
                    figures=None if a.no_figures else a.figures or (d.figures if a.split == "test" else None),
                    noise_seed=a.seed, run_extras=not a.no_extras, split=a.split)
    if a.quick:
        cfg = replace(cfg, max_song_seconds=30.0, extras_song_seconds=30.0, extras=replace(cfg.extras, seeds=3))
    return cfg


def main(argv: list[str] | None = None) -> None:
    cfg = parse_args(argv)
    try:
        results = evaluate(cfg)
    except (FileNotFoundError, ValueError) as err:  # missing dataset / models, malformed files
        raise SystemExit(f"eval: {err}") from None
    write_json(cfg.out, results)
    table = markdown(results)
    if cfg.card is not None:
        write_card_section(cfg.card, table)
        if results["figures"]:  # without new figures the block keeps the last drawn ones
            write_card_section(cfg.card, figures_markdown(results, cfg.card), FIGURES_HEADING, FIGURES, first=True)
    print(table)
    print(f"\nwrote {cfg.out}" + (f" and the eval section of {cfg.card}" if cfg.card is not None else ""))


if __name__ == "__main__":
    main()
