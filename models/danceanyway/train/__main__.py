"""Train one stage: python -m danceanyway.train --stage rps --config cpu --run-name cpu.

Under torchrun the same command trains with DistributedDataParallel:
torchrun --nproc_per_node 4 -m danceanyway.train --stage rps --config paper --run-name paper
"""
from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import torch

from .configs import PRESETS, TRAINABLE_STAGES, AblationConfig, preset
from .data import DEFAULT_DATASET, load_dataset
from .loop import DEFAULT_RUNS, train_stage


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="python -m danceanyway.train", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--stage", required=True, choices=TRAINABLE_STAGES)
    p.add_argument("--config", default="cpu", choices=sorted(PRESETS))
    p.add_argument("--data", type=Path, default=DEFAULT_DATASET, help="dataset build (or base with latest/)")
    p.add_argument("--run-name", default=None, help="checkpoint folder name (default: the config name)")
    p.add_argument("--runs-dir", type=Path, default=DEFAULT_RUNS)
    p.add_argument("--ablation", default="none", choices=["none", "no-bps", "no-rtc", "no-rand"])
    p.add_argument("--epochs", type=int, default=None, help="override the config's epochs for this stage")
    p.add_argument("--max-steps", type=int, default=None, help="stop (and checkpoint) after this many steps")
    p.add_argument("--threads", type=int, default=None, help="torch CPU threads (default: the config's)")
    p.add_argument("--seed", type=int, default=None)
    p.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                   help="override one config field for a new run, e.g. loss.bps_draws=16 (repeatable)")
    p.add_argument("--no-progress", action="store_true")
    return p.parse_args(argv)


def override(cfg: object, assignment: str) -> None:
    """Set a dotted dataclass field of cfg from "a.b=value", parsed as the field's current type."""
    path, sep, raw = assignment.partition("=")
    names = path.strip().split(".")
    if not sep or not all(names):
        raise SystemExit(f"--set {assignment!r}: expected FIELD=VALUE, e.g. bps.canonical_heading=true")
    target = cfg
    for name in names[:-1]:
        if not dataclasses.is_dataclass(target) or not hasattr(target, name):
            raise SystemExit(f"--set {assignment!r}: no config section {name!r}")
        target = getattr(target, name)
    field = names[-1]
    if not dataclasses.is_dataclass(target) or field not in {f.name for f in dataclasses.fields(target)}:
        raise SystemExit(f"--set {assignment!r}: no field {field!r}")
    current = getattr(target, field)
    raw = raw.strip()
    try:
        if isinstance(current, bool):
            if raw.lower() not in ("true", "false", "1", "0"):
                raise ValueError(raw)
            value: object = raw.lower() in ("true", "1")
        elif isinstance(current, (int, float, str)):
            value = type(current)(raw)
        else:
            raise SystemExit(f"--set {assignment!r}: {field} is a {type(current).__name__}, not a number, flag or string")
    except ValueError:
        kind = {bool: "true or false", int: "an integer", float: "a number"}.get(type(current), "a string")
        raise SystemExit(f"--set {assignment!r}: {raw!r} is not {kind}") from None
    setattr(target, field, value)


def main(argv: list[str] | None = None) -> None:
    args = parse_args(argv)
    cfg = preset(args.config)
    cfg = cfg.replace(ablation=AblationConfig.from_name(args.ablation))
    if args.seed is not None:
        cfg = cfg.replace(run=dataclasses.replace(cfg.run, seed=args.seed))
    if args.threads is not None:
        cfg = cfg.replace(run=dataclasses.replace(cfg.run, threads=args.threads))
    for assignment in args.set:
        override(cfg, assignment)
    if args.epochs is not None:
        cfg.optim(args.stage).epochs = args.epochs
    torch.set_num_threads(cfg.run.threads)
    run_name = args.run_name or (cfg.name if args.ablation == "none" else f"{cfg.name}-{args.ablation}")
    data = load_dataset(args.data)
    path = train_stage(args.stage, cfg, data, run_name, args.runs_dir, args.max_steps, not args.no_progress)
    print(f"{args.stage}: checkpoint {path}")


if __name__ == "__main__":
    main()
