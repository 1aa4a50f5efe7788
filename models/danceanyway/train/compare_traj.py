"""Compare the shipped non-autoregressive trajectory predictor with the paper's
autoregressive one on validation windows (ground-truth poses in, root path out):

- root error: mean distance between the predicted and true root paths over the
  window (both start at the window's first root position), and the drift at its end;
- foot sliding: mean horizontal speed of the feet (ankle, toe) in the frames where the
  ground truth has that foot planted (within 3 cm of its lowest height in the window
  and slower than 0.3 m/s), with the predicted root path; the ground truth's own value
  is the floor, and a root that never moves ("stillRoot") is the baseline to beat;
- PFC (EDGE's physical foot contact score, danceanyway.eval.metrics).

python -m danceanyway.train.compare_traj --run-name cpu   (writes <run>/traj_compare.json)
"""
from __future__ import annotations

import argparse
import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from danceanyway.eval.features import world_positions
from danceanyway.eval.metrics import physical_foot_contact
from danceanyway.nets import TrajectoryPredictor

from .data import DEFAULT_DATASET, Windows, load_dataset
from .loop import DEFAULT_RUNS, load_checkpoint, stage_dir


@dataclass(frozen=True)
class ContactConfig:
    height_margin_m: float = 0.03
    max_speed_m_s: float = 0.3
    fps: float = 10.0
    feet: tuple[str, ...] = ("left_ankle", "left_toe", "right_ankle", "right_toe")


def foot_sliding(pred: np.ndarray, truth: np.ndarray, joints: list[int], cfg: ContactConfig) -> float:
    """Mean horizontal foot speed (m/s) of pred (T, 23, 3) in truth's contact frames."""
    speeds = []
    for j in joints:
        height = truth[:, j, 1]
        true_speed = np.linalg.norm(np.diff(truth[:, j, [0, 2]], axis=0), axis=-1) * cfg.fps  # (T − 1,)
        planted = (height[1:] < height.min() + cfg.height_margin_m) & (true_speed < cfg.max_speed_m_s)
        pred_speed = np.linalg.norm(np.diff(pred[:, j, [0, 2]], axis=0), axis=-1) * cfg.fps
        speeds.append(pred_speed[planted])
    joined = np.concatenate(speeds)
    return float(joined.mean()) if len(joined) else float("nan")


def trajectory_metrics(disp: np.ndarray, w: Windows, bone_lengths: np.ndarray, joints: list[int],
                       cfg: ContactConfig) -> dict[str, float]:
    """disp (N, T, 3) predicted root displacements for the windows w."""
    true_disp = w.root_disp.numpy()
    path, true_path = np.cumsum(disp, axis=1), np.cumsum(true_disp, axis=1)
    err = np.linalg.norm(path - true_path, axis=-1)  # (N, T)
    slide, pfc = [], []
    for i in range(len(w)):
        poses = w.poses[i].numpy()
        pred = world_positions(poses, path[i], bone_lengths)
        truth = world_positions(poses, true_path[i], bone_lengths)
        slide.append(foot_sliding(pred, truth, joints, cfg))
        pfc.append(physical_foot_contact(pred))
    return {"rootErrorMeanM": float(err.mean()), "rootDriftEndM": float(err[:, -1].mean()),
            "footSlidingMps": float(np.nanmean(slide)), "pfc": float(np.mean(pfc))}


def predict(net: TrajectoryPredictor, w: Windows, batch: int = 64) -> np.ndarray:
    net.eval()
    out = []
    with torch.no_grad():
        for i in range(0, len(w), batch):
            out.append(net(w.poses[i:i + batch]).numpy())
    return np.concatenate(out)


def compare(runs: Path, run_name: str, data_root: Path, max_windows: int = 256) -> dict:
    data = load_dataset(data_root)
    n = min(len(data.val), max_windows)
    w = data.val.take(list(range(n)), torch.device("cpu"))
    lengths = np.asarray(data.skeleton.bone_lengths)
    cfg = ContactConfig()
    joints = [data.skeleton.joint(name) for name in cfg.feet]
    truth = trajectory_metrics(w.root_disp.numpy(), w, lengths, joints, cfg)
    still = trajectory_metrics(np.zeros_like(w.root_disp.numpy()), w, lengths, joints, cfg)
    results = {"windows": n, "groundTruth": truth, "stillRoot": still}
    for stage in ("traj", "traj_ar"):
        path = stage_dir(runs, run_name, stage) / "ckpt.pt"
        if not path.exists():
            continue
        ckpt = load_checkpoint(path)
        traj_cfg = ckpt["config"].traj
        net = TrajectoryPredictor(data.skeleton, dataclasses.replace(traj_cfg, autoregressive=stage == "traj_ar"))
        net.load_state_dict(ckpt["models"][stage])
        results[stage] = {"epochs": ckpt["progress"].epoch, **trajectory_metrics(predict(net, w), w, lengths, joints, cfg)}
    return results


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(prog="python -m danceanyway.train.compare_traj", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--run-name", default="cpu")
    p.add_argument("--runs-dir", type=Path, default=DEFAULT_RUNS)
    p.add_argument("--data", type=Path, default=DEFAULT_DATASET)
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    results = compare(args.runs_dir, args.run_name, args.data)
    out = args.runs_dir / args.run_name / "traj_compare.json"
    out.write_text(json.dumps(results, indent=1) + "\n")
    print(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
