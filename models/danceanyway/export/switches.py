"""The engine's tempo warp in an exported set's spec.json, without exporting it again:
python -m danceanyway.export.switches --tempo-warp [--tempo-warp-bpm 87.5 …] DIR [DIR ...]
python -m danceanyway.export.switches --no-tempo-warp DIR [DIR ...]

The warp is the engine's (web/generation/tempo-warp.ts, eval/tempo_warp.py): the graphs,
seeds and fixture do not change, only the spec's `tempoWarp` field. `export --tempo-warp`
writes the same field at export; the options here are that command's.
"""
from __future__ import annotations

import argparse
import json
from datetime import datetime, timezone
from pathlib import Path

from danceanyway.eval import tempo_warp as TW

from . import artifacts as A


def add_tempo_warp_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--tempo-warp", action="store_true",
                   help="write tempoWarp to spec.json: the engine runs the networks at a reference tempo and plays "
                        "the motion at the song's (web/generation/tempo-warp.ts, eval/tempo_warp.py)")
    p.add_argument("--tempo-warp-bpm", type=float, default=TW.TempoWarpSpec.reference_bpm,
                   help="its reference tempo (default: the train split's median tempo)")
    p.add_argument("--tempo-warp-exponent", type=float, default=TW.TempoWarpSpec.exponent,
                   help="its exponent (1: the dance's rate in proportion to the tempo)")
    p.add_argument("--tempo-warp-features", choices=TW.FEATURES, default=TW.TempoWarpSpec.features,
                   help="how the features are read at the warped instants: the nearest row, or two interpolated "
                        "(the first version's; the networks move less on the smoothed rows)")
    p.add_argument("--tempo-warp-read-back", choices=TW.READ_BACK, default=TW.TempoWarpSpec.read_back,
                   help="how the motion is read back at the song's frames: Catmull-Rom through four warped frames, "
                        "or linear between two (the first version's; it cuts the motion's corners)")


def tempo_warp_of(args: argparse.Namespace) -> dict | None:
    """The spec's tempoWarp field the options ask for; None without --tempo-warp."""
    if not args.tempo_warp:
        return None
    return TW.TempoWarpSpec(reference_bpm=args.tempo_warp_bpm, exponent=args.tempo_warp_exponent,
                            features=args.tempo_warp_features, read_back=args.tempo_warp_read_back).to_spec()


def set_tempo_warp(folder: Path, warp: dict | None) -> None:
    """Writes (or, with None, removes) the set's tempoWarp."""
    path = folder / "spec.json"
    if not path.exists():
        raise SystemExit(f"switches: no exported set at {folder} (spec.json missing)")
    spec = json.loads(path.read_text())
    if warp is None:
        spec.pop("tempoWarp", None)
    else:
        spec["tempoWarp"] = warp
    spec["createdAt"] = datetime.now(timezone.utc).isoformat(timespec="seconds")
    A.write_json(path, spec)


def main(argv: list[str] | None = None) -> None:
    p = A.set_cli("python -m danceanyway.export.switches", __doc__)
    add_tempo_warp_args(p)
    p.add_argument("--no-tempo-warp", action="store_true", help="remove tempoWarp: the networks run at the song's tempo")
    args = p.parse_args(argv)
    if args.tempo_warp == args.no_tempo_warp:
        p.error("give one of --tempo-warp and --no-tempo-warp")
    warp = tempo_warp_of(args)
    for folder in args.folders:
        set_tempo_warp(folder, warp)
        print(f"{folder}/spec.json: " + (f"tempoWarp {json.dumps(warp)}" if warp else "no tempoWarp"))


if __name__ == "__main__":
    main()
