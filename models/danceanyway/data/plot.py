"""report/skeleton_check.html: a self-contained SVG page to eyeball the joint mapping.

Each frame is turned about the vertical so the body's facing (from the
shoulder names) points at the viewer, then drawn from the front (the figure's
left on your right) and from its right side (facing to the right of the
panel). Left joints are blue, right joints red. If the names were swapped,
the toes would point backwards in the side view and away in the top view.
"""
from __future__ import annotations

from html import escape
from pathlib import Path

import numpy as np

from .checks import facing
from .skeleton import BONE_CHILDREN, JOINT_NAMES, PARENTS, ROOT_JOINT

PANEL_W, PANEL_H, PX_PER_M = 280, 330, 150.0
COLOURS = {"left": "#1565c0", "right": "#c62828", "centre": "#555555"}


def _side(joint: int) -> str:
    name = JOINT_NAMES[joint]
    return "left" if name.startswith("left_") else "right" if name.startswith("right_") else "centre"


def face_viewer(pose: np.ndarray) -> np.ndarray:
    """Rotate one (23, 3) pose about +Y around its root so it faces +Z."""
    fwd = facing(pose[None])[0]
    angle = np.arctan2(fwd[0], fwd[2])  # rotate by −angle to bring forward onto +Z
    c, s = np.cos(-angle), np.sin(-angle)
    rot = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    centred = pose - pose[ROOT_JOINT] * np.array([1.0, 0.0, 1.0])
    return centred @ rot.T


def _panel(points_2d: np.ndarray, title: str, labels: bool, on_floor: bool = True) -> str:
    """points_2d (23, 2) metres: horizontal, vertical (up); the lowest point on the floor
    line, or (on_floor False) the root at the panel's centre."""
    x = PANEL_W / 2 + points_2d[:, 0] * PX_PER_M
    if on_floor:
        y = PANEL_H - 20 - (points_2d[:, 1] - points_2d[:, 1].min()) * PX_PER_M
    else:
        y = PANEL_H / 2 - (points_2d[:, 1] - points_2d[ROOT_JOINT, 1]) * PX_PER_M
    parts = [f'<svg width="{PANEL_W}" height="{PANEL_H}" viewBox="0 0 {PANEL_W} {PANEL_H}">',
             f'<rect width="100%" height="100%" fill="#fafafa" stroke="#ccc"/>',
             f'<text x="6" y="16" font-size="12">{escape(title)}</text>',
             f'<line x1="0" y1="{PANEL_H - 20}" x2="{PANEL_W}" y2="{PANEL_H - 20}" stroke="#bbb"/>']
    for child in BONE_CHILDREN:
        parent = PARENTS[child]
        colour = COLOURS[_side(child)]
        width = 4 if JOINT_NAMES[child].endswith("_toe") else 2  # the foot's pointing is the check
        parts.append(f'<line x1="{x[parent]:.1f}" y1="{y[parent]:.1f}" x2="{x[child]:.1f}" y2="{y[child]:.1f}" '
                     f'stroke="{colour}" stroke-width="{width}"/>')
    for j in range(len(JOINT_NAMES)):
        colour = COLOURS[_side(j)]
        parts.append(f'<circle cx="{x[j]:.1f}" cy="{y[j]:.1f}" r="3" fill="{colour}"/>')
        if labels:
            parts.append(f'<text x="{x[j] + 4:.1f}" y="{y[j] - 3:.1f}" font-size="8" fill="{colour}">'
                         f'{j} {escape(JOINT_NAMES[j])}</text>')
    parts.append("</svg>")
    return "".join(parts)


def frame_panels(pose: np.ndarray, caption: str, labels: bool) -> str:
    turned = face_viewer(pose)
    front = _panel(turned[:, [0, 1]], f"{caption} · front (figure faces you)", labels)
    side = _panel(turned[:, [2, 1]], f"{caption} · side (faces right →)", labels)
    top = _panel(np.stack([turned[:, 0], -turned[:, 2]], axis=1), f"{caption} · top (faces down ↓)",
                 labels, on_floor=False)
    return f'<div class="row">{front}{side}{top}</div>'


def write_skeleton_check(path: Path, examples: list[tuple[str, np.ndarray]]) -> None:
    """examples: (caption, (23, 3) world pose in metres) per row."""
    rows = [frame_panels(pose, caption, labels=i < 2) for i, (caption, pose) in enumerate(examples)]
    legend = (f'<p><b style="color:{COLOURS["left"]}">blue = left_*</b>, '
              f'<b style="color:{COLOURS["right"]}">red = right_*</b>, grey = centre (head_a, head_b, spine). '
              "Front view: the figure faces you, so its left side (blue) is on your right. "
              "Side and top views: the toes should point the way the figure faces.</p>")
    html = ("<!doctype html><html><head><meta charset='utf-8'><title>Skeleton check</title>"
            "<style>body{font-family:sans-serif;margin:12px} .row{display:flex;gap:6px;margin:6px 0}</style>"
            f"</head><body><h2>Canonical skeleton check</h2>{legend}{''.join(rows)}</body></html>")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(html)
