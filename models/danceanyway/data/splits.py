"""Deterministic train/val/test splits by sequence (never by window), stratified by genre."""
from __future__ import annotations

import hashlib
from dataclasses import dataclass


@dataclass(frozen=True)
class SplitConfig:
    seed: int = 2024
    val_fraction: float = 0.1
    test_fraction: float = 0.1


def _order_key(seed: int, name: str) -> str:
    # A hash order, not a shuffled list: adding a sequence never moves the others.
    return hashlib.sha256(f"{seed}:{name}".encode()).hexdigest()


def held_out_counts(n: int, config: SplitConfig) -> tuple[int, int]:
    """(val, test) sequence counts for a genre with n sequences.

    At least one test sequence once a genre has 2, and one val once it has 4,
    so small genres are still evaluated; a genre with one sequence stays in
    train (the model should see it; it cannot be both learned and judged).
    """
    test = max(1, round(n * config.test_fraction)) if n >= 2 else 0
    val = max(1, round(n * config.val_fraction)) if n >= 4 else 0
    return val, test


def split_by_genre(genres: dict[str, str], config: SplitConfig) -> dict[str, list[str]]:
    """{"train"|"val"|"test": sorted sequence names} from {name: genre}."""
    splits: dict[str, list[str]] = {"train": [], "val": [], "test": []}
    for genre in sorted(set(genres.values())):
        names = sorted((n for n, g in genres.items() if g == genre), key=lambda n: _order_key(config.seed, n))
        val, test = held_out_counts(len(names), config)
        splits["test"] += names[:test]
        splits["val"] += names[test:test + val]
        splits["train"] += names[test + val:]
    return {split: sorted(names) for split, names in splits.items()}


def split_rule(config: SplitConfig) -> str:
    return (f"per genre, sequences ordered by sha256('{config.seed}:<name>'); the first "
            f"max(1, round({config.test_fraction}·n)) go to test (n ≥ 2), the next "
            f"max(1, round({config.val_fraction}·n)) to val (n ≥ 4), the rest to train; "
            "a genre with one sequence (tango here) is train only")
