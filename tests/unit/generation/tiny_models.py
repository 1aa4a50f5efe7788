"""Writes a tiny model set with the real contract (names, shapes, spec.json, seeds.json).

The three graphs are a few ONNX ops each, so tests can reason about them:
- bps: the last seed pose, moved by the noise, the beat frame and the mean audio level;
- rps: keeps every frame whose mask is 1 exactly; fills the others with the mean known
  pose moved by the noise and the first audio features;
- traj: 0.01 × the mean bone vector of each frame.
Every output is normalized. Usage: tiny_models.py OUT_DIR [--noise-bps N] [--noise-rps N]
[--key-subdivision 2] (key poses half-way between beats too: 40 BPS tokens, spec keySubdivision 2)
[--key-stride N] (RPS given every N-th key pose after the seed: spec keyStride N)
"""
from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

T, S, K, J, D = 70, 20, 20, 23, 73
PARENTS = [2, 2, -1, 2, 3, 4, 5, 2, 7, 8, 9, 10, 2, 12, 13, 14, 2, 16, 17, 18, 19, 13, 4]
NAMES = ["head_a", "head_b", "spine", "right_shoulder", "right_elbow", "right_wrist", "right_hand",
         "right_hip", "right_knee", "right_ankle", "right_heel", "right_toe", "left_shoulder",
         "left_elbow", "left_wrist", "left_hand", "left_hip", "left_knee", "left_ankle", "left_heel",
         "left_toe", "left_hand_extra", "right_hand_extra"]
BONES = J - 1


def const(name: str, value) -> onnx.NodeProto:
    return helper.make_node("Constant", [], [name], value=numpy_helper.from_array(np.asarray(value), name))


def normalize(nodes: list, x: str, out: str) -> None:
    nodes += [
        helper.make_node("Mul", [x, x], [f"{out}_sq"]),
        const(f"{out}_ax", np.array([-1], np.int64)),
        helper.make_node("ReduceSum", [f"{out}_sq", f"{out}_ax"], [f"{out}_ss"], keepdims=1),
        const(f"{out}_eps", np.float32(1e-12)),
        helper.make_node("Add", [f"{out}_ss", f"{out}_eps"], [f"{out}_sse"]),
        helper.make_node("Sqrt", [f"{out}_sse"], [f"{out}_n"]),
        helper.make_node("Div", [x, f"{out}_n"], [out]),
    ]


def slice3(nodes: list, x: str, out: str, axis: int) -> None:
    nodes += [
        const(f"{out}_s", np.array([0], np.int64)), const(f"{out}_e", np.array([3], np.int64)),
        const(f"{out}_a", np.array([axis], np.int64)),
        helper.make_node("Slice", [x, f"{out}_s", f"{out}_e", f"{out}_a"], [out]),
    ]


def unsq(nodes: list, x: str, out: str, axes: list[int]) -> None:
    nodes += [const(f"{out}_ax", np.array(axes, np.int64)), helper.make_node("Unsqueeze", [x, f"{out}_ax"], [out])]


def vi(name: str, shape, dtype=TensorProto.FLOAT):
    return helper.make_tensor_value_info(name, dtype, shape)


def model(nodes, inputs, outputs, name) -> onnx.ModelProto:
    m = helper.make_model(helper.make_graph(nodes, name, inputs, outputs), opset_imports=[helper.make_opsetid("", 17)])
    m.ir_version = 8
    onnx.checker.check_model(m)
    return m


def bps(nb: int, K: int = K) -> onnx.ModelProto:
    n: list = [const("i19", np.array(S - 1, np.int64)), helper.make_node("Gather", ["seed_poses", "i19"], ["last"], axis=1)]
    unsq(n, "last", "last4", [1])  # (B,1,22,3)
    n += [helper.make_node("ReduceMean", ["audio"], ["lvl"], axes=[1, 2], keepdims=1)]
    n += [helper.make_node("Tanh", ["lvl"], ["lvlt"])]
    unsq(n, "lvlt", "lvl4", [3])  # (B,1,1,1)
    slice3(n, "noise", "n3", 2)
    unsq(n, "n3", "n4", [2])  # (B,K,1,3)
    n += [helper.make_node("Cast", ["beat_frames"], ["bff"], to=TensorProto.FLOAT), const("c01", np.float32(0.01)),
          helper.make_node("Mul", ["bff", "c01"], ["bfs"])]
    unsq(n, "bfs", "bf4", [2, 3])
    n += [const("c02", np.float32(0.2)), helper.make_node("Mul", ["n4", "c02"], ["n4s"]),
          helper.make_node("Add", ["last4", "n4s"], ["a1"]), helper.make_node("Add", ["a1", "bf4"], ["a2"]),
          helper.make_node("Add", ["a2", "lvl4"], ["a3"])]
    normalize(n, "a3", "beat_poses")
    ins = [vi("audio", ["B", T, D]), vi("beat_frames", ["B", K], TensorProto.INT64), vi("beat_mask", ["B", K]),
           vi("seed_poses", ["B", S, BONES, 3]), vi("seed_beat_mask", ["B", K]), vi("noise", ["B", K, nb])]
    return model(n, ins, [vi("beat_poses", ["B", K, BONES, 3])], "bps")


def rps(nr: int) -> onnx.ModelProto:
    n: list = []
    unsq(n, "pose_mask", "m4", [2, 3])
    n += [helper.make_node("Mul", ["poses", "m4"], ["known"]), const("ax1", np.array([1], np.int64)),
          helper.make_node("ReduceSum", ["known", "ax1"], ["ksum"], keepdims=1),
          helper.make_node("ReduceSum", ["m4", "ax1"], ["msum"], keepdims=1),
          helper.make_node("Div", ["ksum", "msum"], ["fill"])]
    slice3(n, "noise", "n3", 2)
    unsq(n, "n3", "n4", [2])
    slice3(n, "audio", "au3", 2)
    unsq(n, "au3", "au4", [2])
    n += [const("c03", np.float32(0.3)), helper.make_node("Mul", ["n4", "c03"], ["n4s"]),
          const("c005", np.float32(0.05)), helper.make_node("Mul", ["au4", "c005"], ["au4s"]),
          helper.make_node("Add", ["fill", "n4s"], ["f1"]), helper.make_node("Add", ["f1", "au4s"], ["f2"]),
          const("one", np.float32(1.0)), helper.make_node("Sub", ["one", "m4"], ["inv"]),
          helper.make_node("Mul", ["f2", "inv"], ["f3"]), helper.make_node("Add", ["known", "f3"], ["raw"])]
    normalize(n, "raw", "poses_out")
    ins = [vi("audio", ["B", T, D]), vi("poses", ["B", T, BONES, 3]), vi("pose_mask", ["B", T]), vi("noise", ["B", T, nr])]
    return model(n, ins, [vi("poses_out", ["B", T, BONES, 3])], "rps")


def traj() -> onnx.ModelProto:
    n = [helper.make_node("ReduceMean", ["poses"], ["mean"], axes=[2], keepdims=0),
         const("c", np.float32(0.01)), helper.make_node("Mul", ["mean", "c"], ["root_disp"])]
    return model(n, [vi("poses", ["B", T, BONES, 3])], [vi("root_disp", ["B", T, 3])], "traj")


def io(m: onnx.ModelProto) -> tuple[list, list]:
    def one(v):
        dims = [d.dim_param if d.dim_param else d.dim_value for d in v.type.tensor_type.shape.dim]
        dtype = {TensorProto.FLOAT: "float32", TensorProto.INT64: "int64"}[v.type.tensor_type.elem_type]
        return {"name": v.name, "dtype": dtype, "shape": dims}
    return [one(v) for v in m.graph.input], [one(v) for v in m.graph.output]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--noise-bps", type=int, default=4)
    ap.add_argument("--noise-rps", type=int, default=4)
    ap.add_argument("--key-subdivision", type=int, default=1, choices=(1, 2))
    ap.add_argument("--key-stride", type=int, default=1)
    args = ap.parse_args()
    keys = K * args.key_subdivision
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    models = {}
    for name, m in (("bps", bps(args.noise_bps, keys)), ("rps", rps(args.noise_rps)), ("traj", traj())):
        data = m.SerializeToString()
        (out / f"{name}.onnx").write_bytes(data)
        inputs, outputs = io(m)
        models[name] = {"file": f"{name}.onnx", "sha256": hashlib.sha256(data).hexdigest(), "bytes": len(data),
                        "inputs": inputs, "outputs": outputs}
    children = [j for j, p in enumerate(PARENTS) if p >= 0]
    layout = [{"name": "mfcc", "offset": 0, "size": 20}, {"name": "mfcc_delta", "offset": 20, "size": 20},
              {"name": "mfcc_delta2", "offset": 40, "size": 20}, {"name": "chroma_cens", "offset": 60, "size": 12},
              {"name": "onset_strength", "offset": 72, "size": 1}]
    spec = {"version": "tiny-test", "createdAt": "2026-01-01T00:00:00Z", "fps": 10, "windowFrames": T,
            "seedFrames": S, "hopFrames": T - S, "maxBeats": keys, "joints": NAMES, "parents": PARENTS,
            "boneChildren": children, "boneLengths": [0.1 + 0.01 * b for b in range(BONES)],
            "leftRight": [[12, 3], [13, 4]],
            "feature": {"sampleRateHz": 22050, "hop": 512, "frameSize": 2048, "layout": layout,
                        "mean": [0.0] * D, "std": [1.0] * D},
            "noise": {"bps": args.noise_bps, "rps": args.noise_rps}, "models": models,
            "training": {"data": "none (test graphs)", "config": "tiny", "epochs": 0, "date": "2026-01-01"},
            **({"keySubdivision": args.key_subdivision} if args.key_subdivision != 1 else {}),
            **({"keyStride": args.key_stride} if args.key_stride != 1 else {})}
    (out / "spec.json").write_text(json.dumps(spec, indent=1))
    rng = np.random.default_rng(7)
    seeds = []
    for i in range(3):
        poses = rng.normal(size=(S, BONES, 3)).astype(np.float32)
        poses /= np.linalg.norm(poses, axis=-1, keepdims=True)
        seeds.append({"name": f"tiny-{i}", "poses": poses.round(6).tolist(), "rootHeight": 0.9 + 0.05 * i})
    (out / "seeds.json").write_text(json.dumps({"version": "tiny-test", "seeds": seeds}))
    print(json.dumps({"out": str(out)}), file=sys.stdout)


if __name__ == "__main__":
    main()
