"""Build the training dataset: `python -m danceanyway.data.build --data DIR --out DIR`.

Reads Dance with Melody (or AIST++) folders, gets each song's features from
the TypeScript engine (cached), resamples the motion to 10 fps, splits by
sequence and writes windows, whole sequences, skeleton, stats and a report
into <out>/<build id>/. The build id hashes the input files' sizes and mtimes,
the config and the code (this package and the feature engine), so an unchanged
input is not rebuilt; <out>/latest (link) and <out>/latest.json name the
current build.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Callable

from tqdm import tqdm

from . import aist, dwm
from .buildid import build_id, config_json
from .checks import bone_length_stats, side_check, side_verdict
from .features import FeatureCache, align_to_dance, feature_code_version
from .floor import FloorConfig
from .motion import CM_PER_M, MOTION_FPS, stretch_time
from .outputs import write_build
from .sequence import DanceSequence, process_sequence
from .source import RawSequence, SkippedSequence
from .splits import SplitConfig, split_by_genre, split_rule
from .stretch import MARGIN_SECONDS, StretchJob, stretched_audio
from .windows import WindowConfig

DEFAULT_CACHE = Path("~/.cache/danceanyway")
# The CLI's default: train on the song and dance played from 0.8× to 1.25× as fast
# (issue 16: the dance must follow the tempo; ±5 % did not teach it).
DEFAULT_TEMPO_FACTORS = (0.8, 0.9, 1.1, 1.25)
TEMPO_SOURCES = ("audio", "features")


@dataclass(frozen=True)
class AugmentConfig:
    mirror: bool = True
    tempo_factors: tuple[float, ...] = ()  # e.g. (0.8, 1.25): song and dance 20 % slower / 25 % faster
    splits: tuple[str, ...] = ("train",)  # val/test stay as recorded
    # "audio": the song time-stretched by SoX (pitch kept) and analysed again (stretch.py);
    # "features": the feature rows resampled in time (the builds before issue 16).
    tempo_source: str = "audio"


@dataclass(frozen=True)
class BuildConfig:
    data: Path
    out: Path = DEFAULT_CACHE / "dataset"
    music: Path | None = None  # AIST++ only: folder of <music id>.wav
    feature_cache: Path = DEFAULT_CACHE / "features"
    windows: WindowConfig = field(default_factory=WindowConfig)
    splits: SplitConfig = field(default_factory=SplitConfig)
    augment: AugmentConfig = field(default_factory=AugmentConfig)
    floor: FloorConfig = field(default_factory=FloorConfig)


@dataclass
class Loaded:
    sequences: list[DanceSequence]
    raw: dict[str, RawSequence]
    skipped: list[dict[str, str]]
    fmt: str
    splits: dict[str, list[str]]
    floor: dict[str, dict] = field(default_factory=dict)  # name → FloorFix.as_dict()
    # name → its tempo-stretched copies from re-analysed audio (tempo_source "audio")
    stretched: dict[str, list[DanceSequence]] = field(default_factory=dict)


def _sources(config: BuildConfig) -> tuple[str, list[tuple[str, Callable[[], RawSequence]]]]:
    """(format, [(name, loader)]) for every sequence the data folder holds."""
    root = config.data.expanduser()
    if aist.is_aist_root(root):
        music = (config.music or root / "music").expanduser()
        return "aist++", [(p.stem, lambda p=p: aist.load_aist_sequence(p, music)) for p in aist.find_sequences(root)]
    return "dance-with-melody", [(p.name, lambda p=p: dwm.load_dwm_sequence(p)) for p in dwm.find_sequences(root)]


def load_all(config: BuildConfig, code_version: str, progress: bool = True) -> Loaded:
    fmt, sources = _sources(config)
    if not sources:
        raise FileNotFoundError(f"no sequences found in {config.data}")
    cache = FeatureCache(config.feature_cache.expanduser())
    raws, skipped = [], []
    for name, loader in tqdm(sources, desc="motion", unit="seq", disable=not progress, file=sys.stderr):
        try:
            raws.append(loader())
        except SkippedSequence as skip:
            skipped.append({"name": skip.name, "reason": skip.reason})
    cache.prefetch([raw.audio_path for raw in raws], code_version, progress)
    sequences, raw_by_name, floor = [], {}, {}
    for raw in raws:
        try:
            try:
                features = cache.features_for(raw.audio_path, code_version)
            except (RuntimeError, ValueError, OSError) as err:
                raise SkippedSequence(raw.name, f"feature extraction failed: {err}") from err
            sequence, fix = process_sequence(raw, features, config.windows.frames, config.floor)
            sequences.append(sequence)
            raw_by_name[raw.name] = raw
            if fix is not None:
                floor[raw.name] = fix.as_dict()
        except SkippedSequence as skip:
            skipped.append({"name": skip.name, "reason": skip.reason})
    if not sequences:
        reasons = "; ".join(f"{s['name']}: {s['reason']}" for s in skipped[:5])
        raise RuntimeError(f"no usable sequence in {config.data} ({reasons})")
    names = [s.name for s in sequences]
    if fmt == "aist++":
        official = aist.official_splits(config.data.expanduser())
        splits = {split: [n for n in official[split] if n in names] for split in official}
        in_split = {n for ns in splits.values() for n in ns}
        for seq in [s for s in sequences if s.name not in in_split]:
            skipped.append({"name": seq.name, "reason": "not in any official split (or in ignore_list.txt)"})
        sequences = [s for s in sequences if s.name in in_split]
    else:
        splits = split_by_genre({s.name: s.genre for s in sequences}, config.splits)
    loaded = Loaded(sequences=sequences, raw=raw_by_name, skipped=skipped, fmt=fmt, splits=splits, floor=floor)
    aug = config.augment
    if aug.tempo_factors and aug.tempo_source == "audio":
        names = [n for split in aug.splits for n in splits.get(split, [])]
        loaded.stretched = stretch_from_audio([s for s in sequences if s.name in names], raw_by_name, aug.tempo_factors,
                                              config.feature_cache.expanduser(), cache, code_version, progress)
    return loaded


def stretch_from_audio(sequences: list[DanceSequence], raw: dict[str, RawSequence], factors: tuple[float, ...],
                       cache_dir: Path, cache: FeatureCache, code_version: str,
                       progress: bool) -> dict[str, list[DanceSequence]]:
    """Each sequence played `factor` times faster: the song under it time-stretched by SoX
    and analysed again by the feature engine, the motion resampled to match."""
    jobs: dict[tuple[str, float], StretchJob] = {}
    for seq in sequences:
        offset = raw[seq.name].song_offset_seconds
        start = max(0.0, offset - MARGIN_SECONDS)
        duration = offset - start + seq.frames / MOTION_FPS + MARGIN_SECONDS
        for factor in factors:
            jobs[(seq.name, factor)] = StretchJob(raw[seq.name].audio_path, round(start, 3), round(duration, 3), factor)
    wavs = stretched_audio(list(jobs.values()), cache_dir.parent / "stretched")
    cache.prefetch(list(wavs.values()), code_version, progress)
    out: dict[str, list[DanceSequence]] = {}
    by_name = {s.name: s for s in sequences}
    for (name, factor), job in jobs.items():
        seq = by_name[name]
        features = cache.features_for(wavs[job], code_version)
        positions = stretch_time(seq.positions_m, factor)
        aligned = align_to_dance(features, (raw[name].song_offset_seconds - job.start_seconds) / factor,
                                 positions.shape[0])
        out.setdefault(name, []).append(DanceSequence(
            name=name, genre=seq.genre, audio_path=wavs[job], positions_m=positions[:aligned.frames],
            audio=aligned.features, beat_times_seconds=aligned.beat_times_seconds, tempo_factor=factor))
    return out


def measurements(loaded: Loaded) -> tuple[dict, dict, dict]:
    """Bone-length stats (all used sequences, source rate) and the per-sequence side check."""
    positions_m = [loaded.raw[s.name].positions_cm / CM_PER_M for s in loaded.sequences]
    bones = bone_length_stats(positions_m)
    checks = {s.name: side_check(p) for s, p in zip(loaded.sequences, positions_m)}
    return bones, checks, side_verdict(checks)


def input_files(config: BuildConfig) -> list[Path]:
    """Every file the build may read: the data folder and, for AIST++, the music folder."""
    roots = [config.data.expanduser()] + ([config.music.expanduser()] if config.music else [])
    return sorted(p for root in roots if root.is_dir() for p in root.rglob("*") if p.is_file())


def build(config: BuildConfig, force: bool = False, progress: bool = True) -> Path:
    """Build (or reuse) the dataset for config; returns the build folder."""
    out = config.out.expanduser()
    code_version = feature_code_version()
    ident = build_id(input_files(config), config, code_version)
    target = out / ident
    if (target / "report.json").is_file() and not force:
        print(f"dataset up to date: {target}", file=sys.stderr)
        point_latest(out, ident)
        return target
    loaded = load_all(config, code_version, progress)
    bones, checks, verdict = measurements(loaded)
    staging = out / f".{ident}.partial"
    if staging.exists():
        shutil.rmtree(staging)
    staging.mkdir(parents=True)
    meta = {"build": ident, "data": str(config.data), "floor": loaded.floor, "format": loaded.fmt, "featureCodeVersion": code_version,
            "createdAt": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "splitRule": split_rule(config.splits) if loaded.fmt != "aist++" else
            "AIST++ official crossmodal splits minus ignore_list.txt",
            "configJson": config_json(config), "sideChecks": checks, "leftRightCheck": verdict}
    write_build(staging, loaded, config, bones, meta, progress)
    if target.exists():
        shutil.rmtree(target)
    staging.rename(target)
    point_latest(out, ident)
    return target


def point_latest(out: Path, ident: str) -> None:
    """latest → <ident> (symlink swapped atomically) and latest.json."""
    link = out / "latest"
    tmp = out / ".latest.tmp"
    if tmp.is_symlink() or tmp.exists():
        tmp.unlink()
    os.symlink(ident, tmp)
    os.replace(tmp, link)
    (out / "latest.json").write_text(json.dumps({"build": ident, "path": str(out / ident)}, indent=1) + "\n")


def parse_args(argv: list[str] | None) -> tuple[BuildConfig, bool]:
    parser = argparse.ArgumentParser(prog="python -m danceanyway.data.build", description=__doc__.split("\n")[0])
    parser.add_argument("--data", type=Path, required=True, help="Dance with Melody folder or AIST++ root")
    parser.add_argument("--out", type=Path, default=DEFAULT_CACHE / "dataset")
    parser.add_argument("--music", type=Path, default=None, help="AIST++ music folder (default <data>/music)")
    parser.add_argument("--feature-cache", type=Path, default=DEFAULT_CACHE / "features")
    parser.add_argument("--stride", type=int, default=WindowConfig.stride, help="window stride, frames")
    parser.add_argument("--split-seed", type=int, default=SplitConfig.seed)
    parser.add_argument("--no-mirror", action="store_true", help="no left/right mirrored copies")
    parser.add_argument("--tempo", type=str, default=",".join(f"{t:g}" for t in DEFAULT_TEMPO_FACTORS),
                        help="tempo factors of the train split's stretched copies, e.g. 0.8,1.25 "
                             "('' for none; default %(default)s)")
    parser.add_argument("--tempo-source", choices=TEMPO_SOURCES, default="audio",
                        help="audio: SoX time-stretch + features again (default); features: resample the features")
    parser.add_argument("--no-floor-level", action="store_true", help="keep the capture's floor as recorded")
    parser.add_argument("--force", action="store_true", help="rebuild even when the inputs are unchanged")
    args = parser.parse_args(argv)
    if args.stride < 1:
        parser.error("--stride must be ≥ 1")
    tempo = tuple(float(x) for x in args.tempo.split(",") if x.strip())
    if any(not 0.5 <= t <= 2.0 or t == 1.0 for t in tempo):
        parser.error(f"--tempo factors must be in [0.5, 2] and not 1, got {tempo}")
    config = BuildConfig(data=args.data, out=args.out, music=args.music, feature_cache=args.feature_cache,
                         windows=WindowConfig(stride=args.stride), splits=SplitConfig(seed=args.split_seed),
                         augment=AugmentConfig(mirror=not args.no_mirror, tempo_factors=tempo,
                                               tempo_source=args.tempo_source),
                         floor=FloorConfig(level=not args.no_floor_level))
    return config, args.force


def main(argv: list[str] | None = None) -> int:
    config, force = parse_args(argv)
    target = build(config, force=force)
    report = json.loads((target / "report.json").read_text())
    print(f"dataset: {target}")
    print(f"sequences {len(report['sequences'])}, skipped {len(report['skipped'])}; windows "
          + ", ".join(f"{s} {v['windows']}" for s, v in report["windows"].items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
