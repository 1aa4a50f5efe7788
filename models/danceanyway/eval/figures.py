"""Pictures for the model card: contact sheets and joint speed over time, GT next to generated.

- Contact sheet (one PNG per picked song, `contact-<song>.png`): stick figures every
  `step_s` over `seconds`, the ground truth in the top row and the generated dance below,
  at the same song times. Each row has its own fixed side camera: it looks along the
  dancer's left→right axis at the row's first frame (facing from the shoulder and hip
  lines, camera.py), so the image's horizontal axis is that first frame's forward
  direction and steps forward and back, knee bend and lean show; the camera does not turn
  with the dancer, so turning shows as the figure narrowing and widening. Each panel is
  centred on its frame's root, heights are world heights, the grey line is the row's floor
  (the lowest joint at its first frame), and the dotted trace just below it is the root's path
  since the first frame, seen by the same camera, so travel across the floor shows.
  Anatomical left limbs are blue, right ones red.
- Joint speed (`joint-speed.png`): per song, the root-relative mean joint speed over
  time (movement.py's definition, smoothed with a Gaussian of `smoothing_s`), ground
  truth and generated; left column all joints, right column the legs (knees, ankles and
  feet).

Songs: the first song of each genre (genre order of movement.py), at most `songs`; the
sheet starts `start_s` into the song (or at 0 for a shorter song), past window 0, whose
first frames are the seed bank's. The figures are small line drawings of joint positions,
not the capture itself.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.ndimage import gaussian_filter1d

from ..data.skeleton import JOINT_NAMES, PARENTS, ROOT_JOINT
from .camera import facing_direction
from .features import MOTION_FPS, UP_AXIS, joint_index
from .movement import GENRE_CODES, JOINT_GROUPS, FrameSeries

LEFT_COLOUR, RIGHT_COLOUR, CENTRE_COLOUR = "#2060c0", "#c03020", "#303030"
TRUTH_COLOUR, GENERATED_COLOUR = "#202020", "#e07000"
MARKERS = ("left_hand_extra", "right_hand_extra")  # forearm markers: not limbs, not drawn


@dataclass(frozen=True)
class FigureConfig:
    fps: float = MOTION_FPS
    songs: int = 4
    start_s: float = 20.0
    seconds: float = 4.0
    step_s: float = 0.5
    smoothing_s: float = 0.3
    panel_half_width_m: float = 0.9
    dpi: int = 80


def _pyplot():
    import matplotlib  # deferred: only the figures need it

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def side_view(positions: np.ndarray) -> np.ndarray:
    """(T, 23, 3) → (T, 23, 2): (along the first frame's facing, height), origin at the first root."""
    forward = facing_direction(positions[0])
    origin = positions[0, ROOT_JOINT]
    u = (positions - origin) @ forward
    return np.stack([u, positions[..., UP_AXIS]], axis=-1)


def _bones() -> list[tuple[int, int, str]]:
    skip = {joint_index(m) for m in MARKERS}
    out = []
    for child, parent in enumerate(PARENTS):
        if parent < 0 or child in skip:
            continue
        name = JOINT_NAMES[child]
        colour = LEFT_COLOUR if name.startswith("left") else RIGHT_COLOUR if name.startswith("right") else CENTRE_COLOUR
        out.append((parent, child, colour))
    return out


def pick_songs(names: list[str], genres: list[str], count: int) -> list[int]:
    """Indices of the first song of each genre (known genres first), at most `count`."""
    order = list(GENRE_CODES.values()) + sorted(set(genres) - set(GENRE_CODES.values()))
    picked = [genres.index(g) for g in order if g in genres][:count]
    return picked or list(range(min(count, len(names))))


def sheet_frames(frames: int, cfg: FigureConfig) -> np.ndarray:
    """The frames a contact sheet draws: every step_s over `seconds`, from start_s (or 0)."""
    span = int(round(cfg.seconds * cfg.fps))
    start = int(round(cfg.start_s * cfg.fps))
    if start + span >= frames:
        start = 0
    step = max(1, int(round(cfg.step_s * cfg.fps)))
    return np.arange(start, min(frames, start + span + 1), step)


def _stick_row(ax, motion: np.ndarray, frames: np.ndarray, label: str, cfg: FigureConfig) -> None:
    """One row of the sheet: the frames' stick figures side by side in one axes (fast to draw)."""
    from matplotlib.collections import LineCollection

    window = motion[frames[0] : frames[-1] + 1]
    view = side_view(window)
    floor = float(window[0, :, UP_AXIS].min())
    root_u = view[:, ROOT_JOINT, 0]
    pitch = 2.0 * cfg.panel_half_width_m
    bones = _bones()
    segments, colours, trails, heads = [], [], [], []
    for col, frame in enumerate(frames):
        k = frame - frames[0]
        shift = np.array([col * pitch - root_u[k], 0.0])
        segments += [view[k, [parent, child]] + shift for parent, child, _ in bones]
        colours += [colour for _, _, colour in bones]
        trail = np.clip(root_u[: k + 1] + shift[0], col * pitch - cfg.panel_half_width_m,
                        col * pitch + cfg.panel_half_width_m)  # inside its own panel
        trails.append(np.stack([trail, np.full(k + 1, floor - 0.05)], axis=1))
        heads.append(view[k, [joint_index("head_a"), joint_index("head_b")]].mean(axis=0) + shift)
    clip = (-cfg.panel_half_width_m, len(frames) * pitch - cfg.panel_half_width_m)
    ax.add_collection(LineCollection(trails, colors="#404040", linewidths=1.2, linestyles=":"))
    ax.add_collection(LineCollection(segments, colors=colours, linewidths=1.6))
    heads_xy = np.array(heads)
    ax.plot(heads_xy[:, 0], heads_xy[:, 1], "o", color=CENTRE_COLOUR, ms=5)
    ax.axhline(floor, color="#b0b0b0", lw=0.8)
    for col in range(1, len(frames)):
        ax.axvline(col * pitch - cfg.panel_half_width_m, color="#dddddd", lw=0.8)
    ax.set_xlim(*clip)
    ax.set_ylim(floor - 0.12, floor + 1.88)
    ax.set_aspect("equal")
    ax.set_xticks([col * pitch for col in range(len(frames))], [f"{f / cfg.fps:.1f} s" for f in frames], fontsize=7)
    ax.set_yticks([])
    ax.set_ylabel(label, fontsize=9)


def contact_sheet(path: Path, title: str, truth: np.ndarray, generated: np.ndarray,
                  cfg: FigureConfig = FigureConfig()) -> Path:
    """Two rows (ground truth, generated) of stick figures at the same song times."""
    plt = _pyplot()
    frames = sheet_frames(min(len(truth), len(generated)), cfg)
    width_in = 1.25 * len(frames)
    row_in = width_in * 0.95 * 2.0 / (len(frames) * 2.0 * cfg.panel_half_width_m)  # 2 m of height per row
    fig, axes = plt.subplots(2, 1, figsize=(width_in, 2 * row_in + 0.9), dpi=cfg.dpi)
    for ax, (label, motion) in zip(axes, (("ground truth", truth), ("generated", generated))):
        _stick_row(ax, motion, frames, label, cfg)
    fig.suptitle(f"{title}: side view (blue left, red right; dotted: root path)", fontsize=9)
    fig.subplots_adjust(left=0.04, right=0.99, top=0.9, bottom=0.08, hspace=0.3)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    return path


def speed_series(positions: np.ndarray, joints: list[int], cfg: FigureConfig) -> np.ndarray:
    """Root-relative mean speed of `joints` per frame step, smoothed; (T − 1,) m/s."""
    speed = FrameSeries.of(positions, cfg.fps).joint_speed[:, joints].mean(axis=1)
    return gaussian_filter1d(speed, cfg.smoothing_s * cfg.fps) if cfg.smoothing_s > 0 else speed


def speed_plot(path: Path, names: list[str], truth: list[np.ndarray], generated: list[np.ndarray],
               cfg: FigureConfig = FigureConfig()) -> Path:
    plt = _pyplot()
    everything = [j for j in range(truth[0].shape[1]) if j != ROOT_JOINT]
    legs = [joint_index(n) for g in ("knees", "ankles", "feet") for n in JOINT_GROUPS[g]]
    fig, axes = plt.subplots(len(names), 2, figsize=(10, 1.7 * len(names) + 0.8), dpi=cfg.dpi,
                             squeeze=False, sharex=True)
    for row, (name, t, g) in enumerate(zip(names, truth, generated)):
        for col, (joints, what) in enumerate(((everything, "all joints"), (legs, "legs"))):
            ax = axes[row, col]
            for motion, colour, label in ((t, TRUTH_COLOUR, "ground truth"), (g, GENERATED_COLOUR, "generated")):
                s = speed_series(motion, joints, cfg)
                ax.plot((np.arange(len(s)) + 0.5) / cfg.fps, s, color=colour, lw=1.0, label=label)
            ax.set_title(f"{name}: {what}", fontsize=9)
            ax.set_ylabel("m/s", fontsize=8)
            ax.tick_params(labelsize=7)
            ax.set_ylim(bottom=0)
            ax.set_xlim(0, max(len(m) for m in truth) / cfg.fps)
    axes[0, 0].legend(fontsize=7, loc="upper right")
    for ax in axes[-1]:
        ax.set_xlabel("song time (s)", fontsize=8)
    fig.suptitle("Root-relative mean joint speed", fontsize=10)
    height_in = fig.get_figheight()  # fixed margins: tight_layout would cost as much as the drawing
    fig.subplots_adjust(left=0.07, right=0.99, top=1 - 0.65 / height_in, bottom=0.45 / height_in, hspace=0.45,
                        wspace=0.15)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    return path


def write_figures(folder: Path, names: list[str], genres: list[str], truth: list[np.ndarray],
                  generated: list[np.ndarray], cfg: FigureConfig = FigureConfig()) -> list[Path]:
    """Contact sheets of the picked songs and the joint speed plot of every song; old sheets removed."""
    folder.mkdir(parents=True, exist_ok=True)
    for old in folder.glob("contact-*.png"):
        old.unlink()
    paths = [contact_sheet(folder / f"contact-{names[i]}.png", f"{names[i]} ({genres[i]})", truth[i], generated[i], cfg)
             for i in pick_songs(names, genres, cfg.songs)]
    paths.append(speed_plot(folder / "joint-speed.png", names, truth, generated, cfg))
    return paths

