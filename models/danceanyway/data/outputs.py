"""Writes one build folder: windows, sequences, skeleton, splits, stats, seed bank, report."""
from __future__ import annotations

import json
from collections import Counter
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from tqdm import tqdm

from .motion import MOTION_FPS
from .plot import write_skeleton_check
from .report import report_markdown
from .sequence import DanceSequence
from .skeleton import skeleton_dict
from .windows import SPLITS, concat_windows, cut_windows, save_windows

if TYPE_CHECKING:
    from .build import BuildConfig, Loaded

SEED_BANK_STRIDE = 50  # frames between seed clips taken from one train sequence


def variants(sequence: DanceSequence, split: str, config: "BuildConfig",
             stretched: dict[str, list[DanceSequence]] | None = None) -> list[DanceSequence]:
    """The recorded sequence plus its augmented copies for this split."""
    aug = config.augment
    if split not in aug.splits:
        return [sequence]
    if aug.tempo_source == "audio":
        base = [sequence] + (stretched or {}).get(sequence.name, [])
    else:
        base = [sequence] + [sequence.stretch(t) for t in aug.tempo_factors]
    return base + ([s.mirror() for s in base] if aug.mirror else [])


def write_windows(folder: Path, loaded: "Loaded", config: "BuildConfig", progress: bool) -> dict:
    names = [s.name for s in loaded.sequences]
    by_name = {s.name: s for s in loaded.sequences}
    summary = {}
    bar = tqdm(total=len(names), desc="windows", unit="seq", disable=not progress)
    for split in SPLITS:
        batches, truncated, dropped = [], 0, 0
        for name in loaded.splits[split]:
            for variant in variants(by_name[name], split, config, loaded.stretched):
                batch = cut_windows(variant, names.index(name), config.windows)
                batches.append(batch.arrays)
                truncated += batch.truncated
                dropped += batch.beats_dropped
            bar.update(1)
        arrays = concat_windows(batches, config.windows)
        save_windows(folder / f"windows_{split}.npz", arrays, names)
        summary[split] = {"windows": int(len(arrays["poses"])), "mirrored": int(arrays["mirrored"].sum()),
                          "tempoStretched": int((arrays["tempo_factor"] != 1.0).sum()),
                          "beatTruncatedWindows": truncated, "beatsDropped": dropped,
                          "meanBeats": round(float(arrays["beat_count"].mean()), 2) if len(arrays["poses"]) else 0.0}
        if split == "train":
            write_seed_bank(folder / "seed_bank.npz", arrays, loaded, config)
    bar.close()
    return summary


def write_seed_bank(path: Path, train: dict[str, np.ndarray], loaded: "Loaded", config: "BuildConfig") -> None:
    """Seed material: the first seed_frames of recorded (not augmented) train windows,
    one every SEED_BANK_STRIDE frames so the seeds do not overlap."""
    keep = (~train["mirrored"]) & (train["tempo_factor"] == 1.0) & (train["start_frame"] % SEED_BANK_STRIDE == 0)
    seed = config.windows.seed_frames
    genres = np.asarray([loaded.sequences[i].genre for i in train["seq_index"][keep]], dtype=str)
    np.savez(path, poses=train["poses"][keep, :seed], root_disp=train["root_disp"][keep, :seed],
             seq_index=train["seq_index"][keep], start_frame=train["start_frame"][keep], genre=genres,
             sequence_names=np.asarray([s.name for s in loaded.sequences], dtype=str))


def write_sequences(folder: Path, loaded: "Loaded") -> None:
    folder.mkdir()
    for seq in loaded.sequences:
        poses, root = seq.poses_and_root()
        np.savez(folder / f"{seq.name}.npz", poses=poses, root=root, audio=seq.audio,
                 beat_frames=seq.beat_frames(), genre=np.asarray(seq.genre), audio_path=np.asarray(str(seq.audio_path)))


def feature_stats(loaded: "Loaded") -> dict:
    """Per-dimension mean/std of the raw features over the train sequences' frames."""
    train = [s.audio for s in loaded.sequences if s.name in set(loaded.splits["train"])]
    if not train:
        raise RuntimeError("the train split is empty: no sequence to compute feature statistics from")
    audio = np.concatenate(train).astype(np.float64)
    disp = np.concatenate([np.diff(s.poses_and_root()[1], axis=0) for s in loaded.sequences
                           if s.name in set(loaded.splits["train"])])
    return {"feature": {"mean": audio.mean(axis=0).round(6).tolist(),
                        "std": np.maximum(audio.std(axis=0), 1e-6).round(6).tolist(), "frames": int(len(audio))},
            "rootDisp": {"mean": disp.mean(axis=0).round(6).tolist(), "std": disp.std(axis=0).round(6).tolist()}}


def check_examples(loaded: "Loaded") -> list[tuple[str, np.ndarray]]:
    """A few frames per genre, plus a mirrored copy, for the skeleton picture."""
    examples, seen = [], set()
    for seq in loaded.sequences:
        if seq.genre in seen:
            continue
        seen.add(seq.genre)
        for fraction in (0.25, 0.6):
            frame = int(fraction * seq.frames)
            examples.append((f"{seq.name} frame {frame}", seq.positions_m[frame]))
    first = loaded.sequences[0]
    examples.append((f"{first.name} frame {first.frames // 4} MIRRORED", first.mirror().positions_m[first.frames // 4]))
    return examples


def write_build(folder: Path, loaded: "Loaded", config: "BuildConfig", bones: dict, meta: dict, progress: bool) -> None:
    split_of = {n: split for split, names in loaded.splits.items() for n in names}
    (folder / "skeleton.json").write_text(json.dumps(skeleton_dict(bones["meanMetres"]), indent=1) + "\n")
    (folder / "splits.json").write_text(json.dumps({
        "sequences": [s.name for s in loaded.sequences], "genres": {s.name: s.genre for s in loaded.sequences},
        **loaded.splits, "rule": meta["splitRule"]}, indent=1) + "\n")
    (folder / "stats.json").write_text(json.dumps(feature_stats(loaded)) + "\n")
    window_summary = write_windows(folder, loaded, config, progress)
    write_sequences(folder / "sequences", loaded)
    write_skeleton_check(folder / "report" / "skeleton_check.html", check_examples(loaded))
    genres: dict[str, dict] = {}
    for seq in loaded.sequences:
        entry = genres.setdefault(seq.genre, {"sequences": 0, "minutes": 0.0})
        entry["sequences"] += 1
        entry["minutes"] += seq.minutes
    for entry in genres.values():
        entry["minutes"] = round(entry["minutes"], 3)
    reasons = Counter(s["reason"].split(":")[0] for s in loaded.skipped)
    report = {**meta, "fps": MOTION_FPS, "genres": genres, "splits": loaded.splits, "windows": window_summary,
              "skipped": loaded.skipped, "skippedByReason": dict(reasons),
              "sequences": [{"name": s.name, "genre": s.genre, "split": split_of[s.name], "frames": s.frames,
                             "minutes": round(s.minutes, 3), "beats": int(len(s.beat_times_seconds)),
                             "songOffsetSeconds": round(loaded.raw[s.name].song_offset_seconds, 3),
                             "audioPath": str(s.audio_path)} for s in loaded.sequences],
              "boneLengths": bones["bones"]}
    (folder / "report.md").write_text(report_markdown(report))
    (folder / "report.json").write_text(json.dumps(report, indent=1) + "\n")
