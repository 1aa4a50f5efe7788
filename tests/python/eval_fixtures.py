"""Tiny real ONNX model folders and a tiny dataset folder for the evaluation tests.

The models are small hand-built graphs with the exact ARCHITECTURE.md I/O, chosen so
their behaviour can be predicted:
- bps: every beat pose = the last seed frame + a constant offset C (zero seed → C);
- rps: poses_out = X where the mask is 1, else a constant pose + W_r · noise + W_a · audio;
- traj: root_disp = 0.01 × the first bone vector of each frame.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

from danceanyway.data.skeleton import BONE_CHILDREN, JOINT_NAMES, PARENTS, forward_kinematics, unit_bones

BONES = 22
BEAT_OFFSET = np.full((BONES, 3), 0.01, dtype=np.float32)


def _save(nodes, inputs, outputs, inits, path: Path) -> None:
    graph = helper.make_graph(nodes, path.stem, inputs, outputs, initializer=inits)
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
    onnx.checker.check_model(model)
    onnx.save(model, str(path))


def _f(name: str, shape: list) -> onnx.ValueInfoProto:
    return helper.make_tensor_value_info(name, TensorProto.FLOAT, shape)


def rest_pose() -> np.ndarray:
    """(23, 3) standing pose, metres, root (spine) at 1 m."""
    from test_eval_features import standing_pose  # one pose definition for all eval tests

    return standing_pose()


def write_tiny_export(folder: Path, noise_bps: int = 3, noise_rps: int = 4, seeds: int = 2) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(0)
    pose = unit_bones(rest_pose()[None])[0].astype(np.float32)  # (22, 3)
    _save(
        [
            helper.make_node("Gather", ["seed_poses", "last"], ["seed_last"], axis=1),
            helper.make_node("Add", ["seed_last", "offset"], ["seed_off"]),
            helper.make_node("Unsqueeze", ["beat_mask", "axes"], ["mask4"]),
            helper.make_node("Mul", ["mask4", "zero"], ["zeros4"]),
            helper.make_node("Add", ["seed_off", "zeros4"], ["beat_poses"]),
        ],
        [_f("audio", ["B", 70, 73]), helper.make_tensor_value_info("beat_frames", TensorProto.INT64, ["B", 20]),
         _f("beat_mask", ["B", 20]), _f("seed_poses", ["B", 20, BONES, 3]), _f("seed_beat_mask", ["B", 20]),
         _f("noise", ["B", 20, noise_bps])],
        [_f("beat_poses", ["B", 20, BONES, 3])],
        [numpy_helper.from_array(np.array([19], dtype=np.int64), "last"),
         numpy_helper.from_array(BEAT_OFFSET, "offset"),
         numpy_helper.from_array(np.array([2, 3], dtype=np.int64), "axes"),
         numpy_helper.from_array(np.zeros((1,), dtype=np.float32), "zero")],
        folder / "bps.onnx",
    )
    _save(
        [
            helper.make_node("MatMul", ["noise", "w_noise"], ["n66"]),
            helper.make_node("MatMul", ["audio", "w_audio"], ["a66"]),
            helper.make_node("Add", ["n66", "a66"], ["na66"]),
            helper.make_node("Reshape", ["na66", "shape"], ["na"]),
            helper.make_node("Add", ["na", "base"], ["free"]),
            helper.make_node("Unsqueeze", ["pose_mask", "axes"], ["m4"]),
            helper.make_node("Mul", ["poses", "m4"], ["kept"]),
            helper.make_node("Sub", ["one", "m4"], ["not_m4"]),
            helper.make_node("Mul", ["free", "not_m4"], ["filled"]),
            helper.make_node("Add", ["kept", "filled"], ["poses_out"]),
        ],
        [_f("audio", ["B", 70, 73]), _f("poses", ["B", 70, BONES, 3]), _f("pose_mask", ["B", 70]),
         _f("noise", ["B", 70, noise_rps])],
        [_f("poses_out", ["B", 70, BONES, 3])],
        [numpy_helper.from_array(rng.normal(0, 0.1, (noise_rps, BONES * 3)).astype(np.float32), "w_noise"),
         numpy_helper.from_array(rng.normal(0, 0.01, (73, BONES * 3)).astype(np.float32), "w_audio"),
         numpy_helper.from_array(np.array([0, 0, BONES, 3], dtype=np.int64), "shape"),
         numpy_helper.from_array(pose, "base"),
         numpy_helper.from_array(np.array([2, 3], dtype=np.int64), "axes"),
         numpy_helper.from_array(np.ones((1,), dtype=np.float32), "one")],
        folder / "rps.onnx",
    )
    _save(
        [helper.make_node("Gather", ["poses", "first"], ["bone0"], axis=2),
         helper.make_node("Mul", ["bone0", "scale"], ["root_disp"])],
        [_f("poses", ["B", 70, BONES, 3])],
        [_f("root_disp", ["B", 70, 3])],
        [numpy_helper.from_array(np.array(0, dtype=np.int64), "first"),
         numpy_helper.from_array(np.array(0.01, dtype=np.float32), "scale")],
        folder / "traj.onnx",
    )
    lengths = np.linalg.norm(rest_pose()[list(BONE_CHILDREN)] - rest_pose()[[PARENTS[c] for c in BONE_CHILDREN]], axis=-1)
    spec = {
        "version": 1, "createdAt": "2026-01-01T00:00:00Z", "fps": 10, "windowFrames": 70, "seedFrames": 20,
        "hopFrames": 50, "maxBeats": 20, "boneLengths": lengths.tolist(),
        "joints": list(JOINT_NAMES), "parents": list(PARENTS), "boneChildren": list(BONE_CHILDREN),
        "noise": {"bps": noise_bps, "rps": noise_rps},
        "models": {k: {"file": f"{k}.onnx"} for k in ("bps", "rps", "traj")},
        "training": {"data": "tiny test graphs", "config": "none", "epochs": 0, "date": "2026-01-01"},
    }
    (folder / "spec.json").write_text(json.dumps(spec))
    bank = [unit_bones((rest_pose() + rng.normal(0, 0.05, (20, 23, 3)))).tolist() for _ in range(seeds)]
    (folder / "seeds.json").write_text(json.dumps({"seeds": [{"poses": b, "rootHeight": 0.95} for b in bank]}))
    return folder


def swaying_positions(frames: int, period: int, phase: int, travel_m_s: float, rng: np.random.Generator) -> np.ndarray:
    """(T, 23, 3): the rest pose swinging its forearms, mean-speed minima at phase + n·period.

    Wrists and hands rotate about the elbows (bone lengths kept) by an angle that turns
    round at t = phase + ½ + n·period, so the speed sample between frames b and b + 1
    (the one BAS indexes by b) is the slowest at every beat b.
    """
    t = np.arange(frames)
    motion = np.repeat(rest_pose()[None], frames, axis=0)
    angle = 0.8 * np.cos(np.pi * (t - phase - 0.5) / period) + rng.normal(0, 0.002, frames)
    c, s = np.cos(angle), np.sin(angle)
    for elbow, moving in ((4, (5, 6)), (13, (14, 15))):
        for joint in moving:
            rel = motion[:, joint] - motion[:, elbow]
            y = c * rel[:, 1] - s * rel[:, 2]
            z = s * rel[:, 1] + c * rel[:, 2]
            motion[:, joint, 1] = motion[:, elbow, 1] + y
            motion[:, joint, 2] = motion[:, elbow, 2] + z
    motion[:, :, 0] += travel_m_s * t[:, None] / 10.0
    return motion


def write_tiny_dataset(folder: Path, names: dict[str, list[str]] | None = None, frames: int = 160) -> Path:
    names = names or {"train": [f"tr{i}" for i in range(6)], "val": ["va0"], "test": [f"te{i}" for i in range(3)]}
    (folder / "sequences").mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(7)
    lengths = None
    for split, seqs in names.items():
        for i, name in enumerate(seqs):
            period = 5 + (i % 3)
            positions = swaying_positions(frames + 10 * i, period, i % period, 0.1 * i, rng)
            if lengths is None:
                lengths = np.linalg.norm(positions[0, list(BONE_CHILDREN)] - positions[0, [PARENTS[c] for c in BONE_CHILDREN]], axis=-1)
            poses = unit_bones(positions)
            positions = forward_kinematics(poses, lengths, positions[:, 2])
            np.savez(folder / "sequences" / f"{name}.npz", poses=poses.astype(np.float32),
                     root=positions[:, 2].astype(np.float32),
                     audio=rng.normal(0, 1, (len(poses), 73)).astype(np.float32),
                     beat_frames=np.arange(i % period, len(poses), period), genre=np.array("waltz"),
                     audio_path=np.array(f"/nowhere/{name}.mp3"))
    (folder / "skeleton.json").write_text(json.dumps({"boneLengths": lengths.tolist()}))
    (folder / "splits.json").write_text(json.dumps(names))
    return folder
