"""report.md: the build's report.json, for a person to read."""
from __future__ import annotations


def _table(header: list[str], rows: list[list[object]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines


def report_markdown(report: dict) -> str:
    lines = [f"# Dataset build {report['build']}", "",
             f"Data: `{report['data']}` ({report['format']}); created {report['createdAt']}.", "",
             f"Sequences used: {len(report['sequences'])}; skipped: {len(report['skipped'])}.", "",
             "## Minutes per genre", ""]
    lines += _table(["genre", "sequences", "minutes (10 fps, with song)"],
                    [[g, v["sequences"], f"{v['minutes']:.2f}"] for g, v in sorted(report["genres"].items())])
    lines += ["", "## Windows per split", ""]
    lines += _table(["split", "sequences", "windows", "mirrored", "tempo-stretched", "windows with > max beats"],
                    [[s, len(report["splits"][s]), v["windows"], v["mirrored"], v["tempoStretched"],
                      v["beatTruncatedWindows"]] for s, v in report["windows"].items()])
    lines += ["", f"Split rule: {report['splitRule']}", ""]
    for split, names in report["splits"].items():
        lines.append(f"- {split}: {', '.join(names) if names else '(none)'}")
    if report.get("floor"):
        lines += ["", "## Floor (floor.py: turned level, slow residual removed)", ""]
        lines += _table(["name", "tilt °", "contact spread m before → after", "10 s mean range m before → after",
                         "lowest foot within 3 cm, before → after"],
                        [[n, f["tiltDegrees"], f"{f['before']['contactSpreadM']} → {f['after']['contactSpreadM']}",
                          f"{f['before']['tenSecondMeanRangeM']} → {f['after']['tenSecondMeanRangeM']}",
                          f"{f['before']['within3cm']:.0%} → {f['after']['within3cm']:.0%}"]
                         for n, f in sorted(report["floor"].items())])
    lines += ["", "## Skipped", ""]
    lines += [f"- {s['name']}: {s['reason']}" for s in report["skipped"]] or ["(none)"]
    lines += ["", "## Sequences", ""]
    lines += _table(["name", "genre", "split", "frames", "minutes", "beats", "song offset s"],
                    [[s["name"], s["genre"], s["split"], s["frames"], f"{s['minutes']:.2f}", s["beats"],
                      f"{s['songOffsetSeconds']:.2f}"] for s in report["sequences"]])
    check = report["leftRightCheck"]
    lines += ["", "## Left/right check", "",
              f"Naming confirmed: **{check['namingConfirmed']}** over {check['sequences']} sequences: heel→toe "
              f"points along (left_shoulder − right_shoulder) × up in {check['toeForwardMin']:.1%} (worst "
              f"sequence) / {check['toeForwardMean']:.1%} (mean) of frames; knees bend forward in "
              f"{check['kneeForwardMean']:.1%}. Per sequence in report.json. Picture: "
              "`report/skeleton_check.html`.", "", "## Bone lengths (metres, 25 fps source frames)", ""]
    lines += _table(["bone", "mean", "within-seq std", "across-seq std", "CV %"],
                    [[b["bone"], b["meanM"], b["withinSeqStdM"], b["acrossSeqStdM"], b["cvPercent"]]
                     for b in report["boneLengths"]])
    lines += ["", "## Config", "", "```json", report["configJson"], "```", ""]
    return "\n".join(lines)
