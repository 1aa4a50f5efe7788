"""Export to public/models/: python -m danceanyway.export --run-name cpu

`--untrained --config cpu` exports random-weight networks with the real spec, so the
web app can be built before training ends (spec.training.data = "untrained").
"""
from __future__ import annotations

import argparse
from pathlib import Path

import torch

from danceanyway.train.configs import PRESETS
from danceanyway.train.data import DEFAULT_DATASET
from danceanyway.train.loop import DEFAULT_RUNS

from .pipeline import export_set, fixture_window, foot_shape, load_trained, seed_bank, untrained
from .switches import add_tempo_warp_args, tempo_warp_of

REPO_MODELS = Path(__file__).resolve().parents[3] / "public" / "models"


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="python -m danceanyway.export", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--run-name", default="cpu")
    p.add_argument("--runs-dir", type=Path, default=DEFAULT_RUNS)
    p.add_argument("--rps-run", default=None, help="take RPS from this run (an ablation), the rest from --run-name")
    p.add_argument("--bps-run", default=None, help="take BPS from this run (a BPS variant), the rest from --run-name")
    p.add_argument("--allow-unfinished", action="store_true", help="export the latest checkpoints of a run still training")
    p.add_argument("--untrained", action="store_true")
    p.add_argument("--config", default="cpu", choices=sorted(PRESETS), help="with --untrained")
    p.add_argument("--data", type=Path, default=DEFAULT_DATASET, help="dataset build for seeds and the fixture")
    p.add_argument("--no-data", action="store_true", help="synthetic seeds and placeholder bone lengths")
    p.add_argument("--foot-shape", action="store_true",
                   help="write the train split's foot ranges to spec.json (footShape): the engine then keeps "
                        "every foot in the capture's shape (eval/foot_shape.py); without it the feet are as predicted")
    add_tempo_warp_args(p)
    p.add_argument("--key-stride", type=int, default=1,
                   help="write keyStride to spec.json: RPS is given every N-th key pose after the seed "
                        "(for an RPS trained with loss.rps_key_thin / rps_key_stride); 1 = every beat")
    p.add_argument("--no-slim", action="store_true",
                   help="keep the graphs as torch.onnx exports them (not slimmed: the same outputs, about twice the "
                        "nodes, no inferred shapes, and onnxruntime-web sessions that take 2-3x as long to create)")
    p.add_argument("--out", type=Path, default=REPO_MODELS)
    return p.parse_args(argv)


def main(argv: list[str] | None = None) -> None:
    args = parse_args(argv)
    torch.set_num_threads(1)
    data_root = None if args.no_data else args.data
    nets = untrained(args.config, data_root) if args.untrained else load_trained(args.runs_dir, args.run_name, args.rps_run, args.allow_unfinished, args.bps_run)
    data_root = nets.data_root if not args.no_data else None
    seeds, source = seed_bank(data_root)
    feet = foot_shape(data_root, nets.skeleton) if args.foot_shape else None
    warp = tempo_warp_of(args)
    bps_cfg = nets.bps.cfg
    fixture = fixture_window(data_root, int(getattr(bps_cfg, "key_subdivision", 1)), bps_cfg.max_beats)
    if args.key_stride < 1:
        raise SystemExit(f"--key-stride {args.key_stride}: should be at least 1")
    spec = export_set(nets, args.out, seeds, source, fixture, feet, warp, args.key_stride, slim=not args.no_slim)
    total = sum(m["bytes"] for m in spec["models"].values())
    for name, m in spec["models"].items():
        print(f"{name}.onnx: {m['bytes'] / 1e6:.2f} MB  sha256 {m['sha256'][:12]}…")
    print(f"total {total / 1e6:.2f} MB; {len(seeds)} seeds ({source}); training: {spec['training']['data']}")
    if "footShape" in spec:
        f = spec["footShape"]
        print(f"feet: foot angle {f['footAngleDeg'][0]}–{f['footAngleDeg'][1]}°, shin–sole ≥ {f['minShinSoleDeg']}° ({f['source']})")
    if "tempoWarp" in spec:
        w = spec["tempoWarp"]
        print(f"tempo warp: reference {w['referenceBpm']} BPM, exponent {w['exponent']}, rate {w['minRate']}–{w['maxRate']}, "
              f"features {w['features']}, read back {w['readBack']}")


if __name__ == "__main__":
    main()
