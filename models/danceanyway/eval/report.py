"""The evaluation's outputs: results JSON, the Table-1-like markdown, the model card section."""
from __future__ import annotations

import json
import math
import os
from pathlib import Path

BEGIN = "<!-- eval:begin -->"
END = "<!-- eval:end -->"
FIGURES = ("<!-- figures:begin -->", "<!-- figures:end -->")
FIGURES_HEADING = "## What the dances look like"

COLUMNS = (("fid_k", "FID_k ↓"), ("fid_g", "FID_g ↓"), ("div_k", "Div_k →"), ("div_g", "Div_g →"),
           ("bas", "BAS ↑"), ("pfc", "PFC ↓"), ("fid_k_2d", "2D FID_k ↓"), ("div_k_2d", "2D Div_k →"),
           ("bas_2d", "2D BAS ↑"), ("motion_beats_per_s", "motion beats/s"))
COMPETITORS = ("ablation", "baseline")


def _fmt(value: object, digits: int = 3) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.{digits}f}" if abs(value) < 1000 else f"{value:.4g}"
    return str(value)


def goal_check(rows: list[dict]) -> dict:
    """The issue's goal: the full model beats every ablation and baseline on FID_k and BAS,
    and its diversity is within 10 % of the ground truth's."""
    by_kind = {r["name"]: r for r in rows if "fid_k" in r}
    full = next((r for r in rows if r.get("kind") == "model" and "fid_k" in r), None)
    truth = next((r for r in rows if r.get("kind") == "ground truth"), None)
    if full is None or truth is None:
        return {"evaluated": False, "note": "no full-model or ground-truth row"}
    others = [r for r in by_kind.values() if r.get("kind") in COMPETITORS]
    fid_losses = {r["name"]: full["fid_k"] - r["fid_k"] for r in others if r["fid_k"] <= full["fid_k"]}
    bas_losses = {r["name"]: r["bas"] - full["bas"] for r in others if r["bas"] >= full["bas"]}
    div = {k: (full[k] - truth[k]) / truth[k] if truth[k] else None for k in ("div_k", "div_g")}
    return {
        "evaluated": True,
        "fidKBeatsAll": not fid_losses, "fidKBehindBy": fid_losses,
        "basBeatsAll": not bas_losses, "basBehindBy": bas_losses,
        "diversityRelativeToGroundTruth": div,
        "diversityWithin10Percent": all(v is not None and abs(v) <= 0.10 for v in div.values()),
        "comparedWith": [r["name"] for r in others],
    }


def joint_mapping_table() -> list[str]:
    """The SMPL → ours joint table, taken from the features module's doc (one source)."""
    from . import features

    return [line.strip() for line in (features.__doc__ or "").splitlines() if line.strip().startswith("|")]


def definitions(results: dict) -> list[str]:
    c = results["config"]
    return [
        "Definitions (code: `models/danceanyway/eval/`):",
        "",
        f"- Everything at {c['fps']:.0f} fps, metres, Y up; generated and real motion alike (the dataset resamples "
        "the 25 fps capture to 10 fps with a low-pass). Positions: unit bones × the dataset's mean bone lengths, "
        "plus the root path.",
        f"- Unit of evaluation: non-overlapping {c['clipSeconds']:.0f} s clips of each test dance (features, PFC); "
        f"BAS per whole dance. FID reference and normalization: the training split's ground truth "
        f"({results['dataset']['referenceClips']} clips), so the Ground truth row is the held-out test dances.",
        "- Kinetic features (AIST++ `extract_kinetic_features`): per joint mean horizontal / vertical kinetic energy "
        "and mean energy expenditure, sliding window 2, frame time 0.1 s (the reference's 1/60 s is its true "
        "frame time), 69-d for our 23 joints.",
        "- Geometric features (AIST++ `ManualFeatures`, 32 relations of Müller et al.), thresholds from our body "
        "(humerus, shoulder and hip width measured on the reference set), the reference's double-speed velocity "
        "unit kept. Joint mapping:",
        "",
        *joint_mapping_table(),
        "",
        "- FID_k / FID_g: Fréchet distance after normalizing both sets by the reference mean and std (Bailando "
        "`quantized_metrics`). Div_k / Div_g: mean pairwise Euclidean distance of the normalized features "
        "(Bailando `calculate_avg_distance`).",
        f"- BAS: motion beats = local minima of the mean joint speed smoothed with σ = "
        f"{c['speedSmoothingSigmaFrames']:.3f} frames; score = mean over music beats (our beat tracker, frame "
        f"round(10 t)) of exp(−d²/2σ²) with σ = {c['beatSigmaFrames']:.2f} frames: Bailando's 5 and 3 frames at "
        "60 fps, kept as times (83 ms, 50 ms).",
        "- PFC (EDGE): root acceleration (up clamped at ≥ 0) / its max × left × right foot horizontal speed (each "
        "foot the slower of ankle and toe, metres per 1/30 s), mean × 10⁴.",
        f"- 2D: pinhole camera {c['cameraDistanceM']:.0f} m in front of the dancer's facing at the start of each "
        "10 s clip, at root height, fixed during the clip; image units are metres at that distance; kinetic "
        "features and BAS (per clip) on the 2D keypoints.",
        "- Feature dimensions constant over the reference set are left out of FID and Div (Bailando's "
        "normalization would divide them by 1e-10): " + ", ".join(
            f"{k} {v}" for k, v in results["dataset"]["constantDimensionsLeftOut"].items() if v) + ".",
        "- Baselines: the test dances paired with the next test song's beats; random 10 s training clips "
        "(drawn from the FID reference set, so their FID only measures sampling noise); the mean training pose "
        "held still.",
        "- Movement: positions relative to the root (the waist) for joint and group speeds |Δq|·fps and "
        "accelerations |q[t+1] − 2q[t] + q[t−1]|·fps², averaged over the other 22 joints (or the group's) and "
        "all frames; root speed: the root's horizontal |Δ(x, z)|·fps; knee bend 1 − cos(hip→knee, knee→ankle) "
        "of both legs, its range the 95th minus the 5th percentile; frames of a genre's songs pooled (genre from "
        "the name DANCE_G_n, G = C, R, T or W), each value generated / ground truth on the same songs.",
    ]


def markdown(results: dict) -> str:
    lines = []
    prov = results["provenance"]
    lines.append(f"Generated by `npm run eval` on {prov['date']} in {prov['runtimeSeconds']:.0f} s "
                 f"({prov['threads']} thread(s)). Models: {prov['models']}. Data: {prov['data']}.")
    if prov.get("untrained"):
        lines.append("")
        lines.append("**These numbers come from an untrained export (random weights): they only show that the "
                     "pipeline runs end to end. Rerun `npm run eval` once training has finished.**")
    lines += ["", "| | " + " | ".join(label for _, label in COLUMNS) + " | clips |",
              "|---|" + "---|" * (len(COLUMNS) + 1)]
    for row in results["table"]:
        if "fid_k" not in row:
            lines.append(f"| {row['name']} | " + " | ".join("–" for _ in COLUMNS) + f" | {row.get('note', '')} |")
            continue
        lines.append(f"| {row['name']} | " + " | ".join(_fmt(row[k]) for k, _ in COLUMNS) + f" | {row['clips']} |")
    lines += ["", "Div → : closer to the ground truth's value is better. Motion beats/s: the density of the "
              "speed minima BAS matches against (music beats: "
              f"{_fmt(results['table'][0].get('music_beats_per_s'), 2)}/s); jittery motion has many and scores "
              "a higher BAS by chance, so read BAS next to it."]
    goal = results.get("goal", {})
    if goal.get("evaluated"):
        lines += ["", "Goal (full model better than every ablation and baseline on FID_k and BAS; diversity "
                  "within 10 % of the ground truth): "
                  f"FID_k {'met' if goal['fidKBeatsAll'] else 'not met, behind ' + _pairs(goal['fidKBehindBy'])}; "
                  f"BAS {'met' if goal['basBeatsAll'] else 'not met, behind ' + _pairs(goal['basBehindBy'])}; "
                  f"diversity {_pairs(goal['diversityRelativeToGroundTruth'], percent=True)} of the ground truth's "
                  f"({'met' if goal['diversityWithin10Percent'] else 'not met'})."]
    lines += movement_markdown(results)
    lines += floor_markdown(results)
    lines += phase_markdown(results)
    lines += ["", "Extra tests (module doc of `eval/extras.py`):", ""]
    lines += [f"- {line}" for line in results.get("extrasSummary", [])]
    notes = [n for n in prov.get("log", []) if "not trained" not in n and " scored in " not in n]
    if notes:
        lines += ["", "Run notes:", ""] + [f"- {n}" for n in notes]
    lines += [""] + definitions(results)
    return "\n".join(lines)


MEASURE_LABELS = {"jointSpeed": "joint speed (root-relative)", "acceleration": "acceleration (root-relative)",
                  "rootSpeed": "root horizontal speed", "kneeRange": "knee-bend range (P5–P95)",
                  "knees": "knees speed", "ankles": "ankles speed", "feet": "feet (heels, toes) speed",
                  "hips": "hips speed", "arms": "arms speed", "head": "head speed"}
ABSOLUTE = dict(jointSpeed="m/s", acceleration="m/s²", rootSpeed="m/s", kneeRange="")


def _ratio(value: float | None) -> str:
    return "–" if value is None else f"{value:.2f}×"


def movement_markdown(results: dict) -> list[str]:
    """Issue 16 item 1: the full model's ratios per genre against their goals, and the ablations'."""
    movement = results.get("movement")
    if not movement or "full" not in movement.get("models", {}):
        return []
    genres = movement["models"]["full"]
    goals = movement["goals"]
    lines = ["", "Movement of the full model, generated / ground truth on the same songs (module doc of "
             "`eval/movement.py`; the goal column is issue 16's; the groups are held to the joint-speed band):", "",
             "| measure | goal | " + " | ".join(f"{g['genre']} ({len(g['songs'])})" for g in genres) + " |",
             "|---|---|" + "---|" * len(genres)]
    for m in movement["measures"]:
        cells = [f"{_ratio(g['ratios'][m])} {'pass' if g['pass'][m] else 'fail'}" for g in genres]
        lines.append(f"| {MEASURE_LABELS.get(m, m)} | {goals[m]} | " + " | ".join(cells) + " |")
    lines += ["", "| ground truth → generated | " + " | ".join(g["genre"] for g in genres) + " |",
              "|---|" + "---|" * len(genres)]
    for m, unit in ABSOLUTE.items():
        cells = [f"{_fmt(g['truth'][m], 2)} → {_fmt(g['generated'][m], 2)}" for g in genres]
        lines.append(f"| {MEASURE_LABELS[m]}{' (' + unit + ')' if unit else ''} | " + " | ".join(cells) + " |")
    core = [g for g in genres if g["genre"] != "all"] or genres
    lines += ["", "Movement goal (issue 16 item 1: joint speed, acceleration, root speed and knee-bend range within "
              "their goals in every genre): "
              f"{'met' if all(g['corePass'] for g in core) else 'not met'} "
              f"({sum(g['corePass'] for g in core)} of {len(core)} genres)."]
    others = {v: rows for v, rows in movement["models"].items() if v != "full"}
    if others:
        lines += ["", "Ablations, all genres pooled: " + "; ".join(
            f"{v}: " + ", ".join(f"{MEASURE_LABELS[m]} {_ratio(r[-1]['ratios'][m])}" for m in ABSOLUTE)
            for v, r in others.items()) + "."]
    if results.get("figures"):
        lines += ["", "Pictures of these dances: the section \"What the dances look like\" at the top of the card."]
    return lines


def floor_markdown(results: dict) -> list[str]:
    floor = results.get("floor")
    if not floor:
        return []
    lines = ["", "Feet and floor (`eval/floor.py`, the engine's grounding included; the ground truth on the "
             "build's levelled floor): lowest foot within 3 cm of the floor, the 10 s mean farthest from it, "
             "and the horizontal speed of foot points on the floor (all, and planted: slower than 0.3 m/s):", "",
             "| | within 3 cm (goal ≥ 90 %) | worst 10 s mean (goal ±3 cm) | sliding m/s | planted sliding m/s "
             "(goal ≤ ground truth) | feet in the capture's shape | ankle above its foot (median) |",
             "|---|---|---|---|---|---|---|"]
    named = [("Ground truth", floor["groundTruth"])] + [(v, r) for v, r in floor["models"].items()]
    for name, r in named:
        shape = f"{r['footShapeShare']:.1%}" if "footShapeShare" in r else "–"
        above = f"{r['ankleAboveFootMedianM'] * 100:.1f} cm" if "ankleAboveFootMedianM" in r else "–"
        lines.append(f"| {name} | {r['nearFloorShare']:.1%} | {r['worstBlockMeanM'] * 100:+.1f} cm | "
                     f"{_fmt(r['slidingMps'])} | {_fmt(r['contactSlidingMps'])} | {shape} | {above} |")
    lines += ["", "Feet in the capture's shape: the angle between ankle→heel and heel→toe inside the train "
              "split's 0.5th–99.5th percentile (`eval/foot_shape.py`; MODEL_CARD.md \"Foot shape\")."]
    return lines


def phase_markdown(results: dict) -> list[str]:
    """Bursts locked to window positions (eval/phase.py), per variant."""
    phase = results.get("windowPhase")
    if not phase:
        return []
    def cell(r: dict) -> str:
        if r["ratio"] is None:
            return "– (songs shorter than a hop)"
        return (f"{r['ratio']:.2f}× at frame {r['worstPhase']} ({'pass' if r['pass'] else 'fail'}); root-relative "
                f"{_fmt(r['rootRelative']['ratio'], 2)}× at frame {r['rootRelative']['worstPhase']}")
    bound = next(iter(phase.values()))["bound"]
    return ["", f"Window positions (`eval/phase.py`): mean joint speed at each frame of the window hop, the fastest "
            f"over the median (a burst locked to window frames; the shipped-motion test's bound {bound}×): "
            + "; ".join(f"{v} {cell(r)}" for v, r in phase.items()) + "."]


def _pairs(values: dict, percent: bool = False) -> str:
    if not values:
        return "none"
    if percent:
        return ", ".join(f"{k} {v * 100:+.0f} %" if v is not None else f"{k} –" for k, v in values.items())
    return ", ".join(f"{k} by {_fmt(v)}" for k, v in values.items())


def write_card_section(card: Path, body: str, heading: str = "## Evaluation", markers: tuple[str, str] = (BEGIN, END),
                       first: bool = False) -> None:
    """Replace the text between the markers; a card without them gets the section appended, or
    with `first` put before its first `## ` section (after the title and introduction)."""
    begin, end = markers
    block = f"{begin}\n{body}\n{end}"
    if not card.exists():
        card.parent.mkdir(parents=True, exist_ok=True)
        card.write_text(f"# Model card\n\n{heading}\n\n{block}\n")
        return
    text = card.read_text()
    if begin in text and end in text and text.index(begin) < text.index(end):
        start, stop = text.index(begin), text.index(end) + len(end)
        card.write_text(text[:start] + block + text[stop:])
    elif first and "\n## " in text:
        at = text.index("\n## ") + 1
        card.write_text(text[:at] + f"{heading}\n\n{block}\n\n" + text[at:])
    else:
        card.write_text(text.rstrip("\n") + f"\n\n{heading}\n\n{block}\n")


def figures_markdown(results: dict, card: Path | None = None) -> str:
    """The pictures block near the top of the card, links relative to `card`; "" without figures."""
    figures = results.get("figures") or []
    if not figures:
        return ""
    base = card.resolve().parent if card is not None else None
    repo = Path(__file__).resolve().parents[3]

    def link(p: str) -> str:
        path = Path(p) if Path(p).is_absolute() else repo / p
        return Path(os.path.relpath(path, base)).as_posix() if base is not None else p

    sheets = [p for p in figures if Path(p).name.startswith("contact-")]
    lines = ["Drawn by `npm run eval` with the Evaluation section's numbers below (module doc of "
             "`eval/figures.py`). Ground truth (top rows) next to the full model's dance (bottom rows) "
             f"on {len(sheets)} test songs, side view every 0.5 s:", ""]
    lines += "\n\n".join(f"![{Path(p).stem}]({link(p)})" for p in sheets).split("\n")
    lines += ["", "Root-relative mean joint speed over each test song, ground truth and generated:", ""]
    lines += [f"![{Path(p).stem}]({link(p)})" for p in figures if p not in sheets]
    return "\n".join(lines)


def write_json(path: Path, results: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)

    def clean(v: object) -> object:
        if isinstance(v, float) and not math.isfinite(v):
            return None
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [clean(x) for x in v]
        if hasattr(v, "item"):  # numpy scalars
            return clean(v.item())
        return v

    path.write_text(json.dumps(clean(results), indent=1, ensure_ascii=False) + "\n")
