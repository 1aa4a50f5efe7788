"""Where the motion's speed is lost between the data and the shipped dance (issue 16).

Each row is a ratio of root-relative mean joint speed (or root speed), generated over the
data's, on the same windows or songs; the frames a network is given (seed frames) are
left out, so only what it made is measured.

From the training checkpoints (`~/.cache/danceanyway/runs/<run>/<stage>/ckpt.pt`), on the
val windows of the dataset build:
- BPS: the mean beat-to-beat joint change of its beat poses over the data's;
- RPS given the true beat poses, and given BPS's: joint speed over the data's (legs too);
- the trajectory network given the true poses: root speed and window travel over the data's;
- the key poses' own ceiling: the true key poses interpolated (nlerp of each bone, frame by
  frame between keys) at the beats and at half beats too (keySubdivision 2), joint speed
  over the data's on the frames from the seed's last to the last key: what RPS would keep if
  it only interpolated its keys;
- the same per genre (`byGenre`, up to `windows` val windows of each), where the build
  knows each sequence's genre.
From the exported models (what the app runs), per song of a split:
- every window seeded with the data's own 20 frames before it (no error carried from
  window to window) against the free whole-song generation: if the two agree, the loss is
  in the networks, not in the long-song chaining.

    python -m danceanyway.eval.where_lost --split val --out models/eval/where_lost.json
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from ..data.skeleton import ROOT_JOINT
from .features import world_positions
from .generate import DanceModel, GenerationConfig, key_frames, window_keys
from .noise import GaussianNoise
from .sequences import open_dataset

LEG_JOINTS = tuple(f"{side}_{part}" for side in ("left", "right") for part in ("knee", "ankle"))


def joint_speed(positions: np.ndarray) -> np.ndarray:
    """(T, J, 3) → (T−1,) root-relative mean joint speed per step, m/frame (the root left out)."""
    rel = positions - positions[:, ROOT_JOINT:ROOT_JOINT + 1]
    step = np.linalg.norm(np.diff(rel, axis=0), axis=-1)
    return np.delete(step, ROOT_JOINT, axis=1).mean(axis=1)


def checkpoint_report(runs_dir: Path, bps_run: str, rps_run: str, traj_run: str, data_root: Path | None,
                      windows: int = 320, seed: int = 0) -> dict:
    """The three networks of the runs on the first `windows` val windows (torch, one draw)."""
    import dataclasses

    import torch

    from ..nets import BeatPoseSynthesis, RepletionGenerator, TrajectoryPredictor
    from ..train import motion_losses as M
    from ..train.data import load_dataset
    from ..train.loop import load_checkpoint

    torch.manual_seed(seed)
    data = load_dataset(data_root)
    kin = M.Kinematics(data.skeleton)
    cb = load_checkpoint(runs_dir / bps_run / "bps" / "ckpt.pt")
    cr = load_checkpoint(runs_dir / rps_run / "rps" / "ckpt.pt")
    ct = load_checkpoint(runs_dir / traj_run / "traj" / "ckpt.pt")
    bps = BeatPoseSynthesis(data.skeleton, cb["config"].bps)
    bps.load_state_dict(cb["models"]["bps"])
    rps = RepletionGenerator(data.skeleton, cr["config"].rps)
    rps.load_state_dict(cr["models"]["rps"])
    traj_cfg = ct["config"].traj
    traj = TrajectoryPredictor(data.skeleton, dataclasses.replace(
        traj_cfg, autoregressive=False, canonical_heading=getattr(traj_cfg, "canonical_heading", False)))
    traj.set_stats(torch.from_numpy(data.disp_std))
    traj.load_state_dict(ct["models"]["traj"])
    for net in (bps, rps, traj):
        net.eval()
    probe = _Probe(kin, cb["config"].bps.seed_frames, [data.skeleton.joint(name) for name in LEG_JOINTS])

    def measure(index: list[int]) -> dict:
        return _measure(data.val.take(index, torch.device("cpu")), bps, rps, traj, cb["config"], cr["config"], probe)

    report = {"runs": {"bps": bps_run, "rps": rps_run, "traj": traj_run}, "windows": min(len(data.val), windows),
              **measure(list(range(min(len(data.val), windows))))}
    if data.val_genres is not None:
        report["byGenre"] = {str(g): {"windows": int(min((data.val_genres == g).sum(), windows)),
                                      **measure(np.nonzero(data.val_genres == g)[0][:windows].tolist())}
                             for g in sorted(set(data.val_genres.tolist()))}
    return report


class _Probe:
    """Speeds measured on torch poses (B, T, bones, 3) through the skeleton's kinematics."""

    def __init__(self, kin, seed_frames: int, legs: list[int]) -> None:
        self.kin, self.s, self.legs = kin, seed_frames, legs

    def steps(self, poses):
        """(B, T − s, J) per-frame joint steps from the seed's last frame on."""
        pos = self.kin.positions(poses[:, self.s - 1:])
        return (pos[:, 1:] - pos[:, :-1]).norm(dim=-1)

    def speeds(self, poses) -> tuple[float, float]:
        """Mean joint step over every joint and over the legs, frames ≥ seed."""
        step = self.steps(poses)
        return step.mean().item(), step[..., self.legs].mean().item()

    def beat_change(self, beat_poses, mask) -> float:
        pos = self.kin.positions(beat_poses)
        step = (pos[:, 1:] - pos[:, :-1]).norm(dim=-1).mean(-1)
        pair = mask[:, 1:] * mask[:, :-1]
        return ((step * pair).sum() / pair.sum()).item()

    def interpolation_ratio(self, poses, keys: list[np.ndarray]) -> float:
        """Joint speed of the true poses interpolated between `keys` (per window, with the seed
        frames) over the truth's, both on the frames from the seed's last to the last key."""
        import torch

        interp = poses.clone()
        mask = torch.zeros(poses.shape[0], poses.shape[1] - self.s)
        for i, k in enumerate(keys):
            frames = np.unique(np.concatenate([np.arange(self.s), k[k >= self.s]]))
            interp[i] = torch.from_numpy(interpolate_keys(poses[i].numpy(), frames))
            mask[i, :frames[-1] - self.s + 1] = 1.0
        made, truth = self.steps(interp).mean(-1), self.steps(poses).mean(-1)
        return ((made * mask).sum() / (truth * mask).sum()).item()


def interpolate_keys(poses: np.ndarray, frames: np.ndarray) -> np.ndarray:
    """(T, bones, 3) unit bones → the same with every frame strictly between two of the sorted
    key `frames` replaced by the normalized linear blend of those keys' bones; frames outside
    the keys' span keep their poses."""
    out = poses.copy()
    for a, b in zip(frames[:-1], frames[1:]):
        for t in range(a + 1, b):
            f = (t - a) / (b - a)
            v = (1 - f) * poses[a] + f * poses[b]
            out[t] = v / np.linalg.norm(v, axis=-1, keepdims=True).clip(1e-8)
    return out


def _measure(w, bps, rps, traj, cfg_b, cfg_r, probe: _Probe) -> dict:
    import torch

    from ..train.data import beat_mask, beat_targets, sparse_poses

    n, s = len(w), probe.s
    with torch.no_grad():
        truth, truth_legs = probe.speeds(w.poses)
        x, m = sparse_poses(w, s, True)
        mask = beat_mask(w)
        bn = torch.randn(n, cfg_b.bps.max_beats, cfg_b.bps.noise_dim)
        beat_poses = bps(w.audio, w.beat_frames, mask, w.poses[:, :s], mask * (w.beat_frames < s).float(), bn)
        xb = x.clone()
        rows = torch.arange(n)[:, None].expand_as(w.beat_frames)
        real = (mask > 0) & (w.beat_frames >= s)
        xb[rows[real], w.beat_frames[real]] = beat_poses[real]
        out = {}
        for name, given in (("rpsTrueBeats", x), ("rpsBpsBeats", xb)):
            poses, _ = rps(w.audio, given, m, torch.randn(n, x.shape[1], cfg_r.rps.noise_dim))
            speed, leg_speed = probe.speeds(poses)
            out[name] = {"jointSpeed": speed / truth, "legs": leg_speed / truth_legs}
        gt_change, bps_change = probe.beat_change(beat_targets(w), mask), probe.beat_change(beat_poses, mask)
        beats = [w.beat_frames[i, :int(w.beat_count[i])].numpy() for i in range(n)]
        out["interpolatedTrueKeys"] = {"beats": probe.interpolation_ratio(w.poses, beats),
                                       "halfBeats": probe.interpolation_ratio(w.poses, [key_frames(b, 2) for b in beats])}
        disp = traj(w.poses, None)
        speed_ratio = (disp[:, 1:, [0, 2]].norm(dim=-1).mean() / w.root_disp[:, 1:, [0, 2]].norm(dim=-1).mean()).item()
        travel_ratio = (disp[:, 1:, [0, 2]].sum(1).norm(dim=-1).mean()
                        / w.root_disp[:, 1:, [0, 2]].sum(1).norm(dim=-1).mean()).item()
    return {"truthMps": truth * 10, "bpsBeatChange": {"truthM": gt_change, "bpsM": bps_change, "ratio": bps_change / gt_change},
            **out, "trajFromTruePoses": {"rootSpeed": speed_ratio, "travel": travel_ratio}}


def song_report(model: DanceModel, sequences: list, noise_seed: int = 0) -> dict:
    """Per song: joint speed of GT-seeded windows and of the free whole-song dance over the
    data's, on the frames each window makes (20–69 of every window starting at 50k)."""
    songs, pooled = {}, {"truth": [], "seeded": [], "free": []}
    zero = np.zeros((model.window, 3))
    for sq in sequences:
        frames = sq.frames
        truth = joint_speed(world_positions(sq.poses.astype(np.float32), np.zeros((frames, 3)), model.bone_lengths_m))
        free_poses = model.generate(sq.audio, sq.beat_frames, noise_seed).poses
        free = joint_speed(world_positions(free_poses, np.zeros((frames, 3)), model.bone_lengths_m))
        noise, beats, s = GaussianNoise(noise_seed), np.unique(sq.beat_frames), model.seed_frames
        rows = {"truth": [], "seeded": [], "free": []}
        for start in range(0, frames - model.window + 1, model.hop):
            out, _ = model.run_window(sq.audio[start:start + model.window],
                                      window_keys(beats, start, model.window, model.max_beats, model.key_subdivision),
                                      sq.poses[start:start + s].astype(np.float32), noise, GenerationConfig())
            rows["seeded"].append(joint_speed(world_positions(out, zero, model.bone_lengths_m))[s:].mean())
            rows["truth"].append(truth[start + s:start + model.window - 1].mean())
            rows["free"].append(free[start + s:start + model.window - 1].mean())
        if not rows["truth"]:
            continue
        for key in pooled:
            pooled[key] += rows[key]
        t = float(np.mean(rows["truth"]))
        songs[sq.name] = {"truthMps": t * 10, "gtSeeded": float(np.mean(rows["seeded"])) / t,
                          "free": float(np.mean(rows["free"])) / t}
    t = float(np.mean(pooled["truth"]))
    return {"songs": songs, "all": {"gtSeeded": float(np.mean(pooled["seeded"])) / t,
                                    "free": float(np.mean(pooled["free"])) / t}}


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--models", type=Path, default=Path("public/models"), help="exported models (spec.json)")
    p.add_argument("--split", default="val", choices=("train", "val", "test"))
    p.add_argument("--data", type=Path, default=None, help="dataset build (default: the latest)")
    p.add_argument("--runs-dir", type=Path, default=Path.home() / ".cache/danceanyway/runs")
    p.add_argument("--run", default=None, help="training run of all three stages (default: the models' own)")
    p.add_argument("--rps-run", default=None)
    p.add_argument("--bps-run", default=None)
    p.add_argument("--out", type=Path, default=None)
    args = p.parse_args(argv)
    report: dict = {"models": str(args.models), "split": args.split}
    model = DanceModel(args.models, threads=2)
    report["songs"] = song_report(model, open_dataset(args.data).load_split(args.split))
    run = args.run or model.spec.get("training", {}).get("config")  # train_all.sh: RUN defaults to CONFIG
    stages = {"bps": args.bps_run or run, "rps": args.rps_run or run, "traj": run}
    if run and all((args.runs_dir / r / s / "ckpt.pt").is_file() for s, r in stages.items()):
        report["checkpoints"] = checkpoint_report(args.runs_dir, stages["bps"], stages["rps"], run, args.data)
    else:
        report["checkpoints"] = None  # no training runs on this machine: run scripts/train_all.sh first
    text = json.dumps(report, indent=1)
    if args.out:
        args.out.write_text(text + "\n")
    print(text)


if __name__ == "__main__":
    main()
