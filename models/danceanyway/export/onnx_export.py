"""ONNX export of the three inference networks with the contract's names and shapes.

ARCHITECTURE.md "Models": every input and output has a dynamic batch axis B; beat
slots are fixed at 20 and windows at 70 frames. Graphs use opset 17 and only the ops
in WEB_OPS, which onnxruntime-web runs on both its WASM and WebGPU backends.

Each graph is slimmed after the exporter (onnxslim: constants folded, the exporter's
shape arithmetic on the fixed axes computed once, duplicate nodes merged; the RPS graph
goes from 2504 nodes to 1201) and carries ONNX's inferred shapes, so that onnxruntime-web
creates the three sessions in about 0.4x the time (docs/JOURNEY.md "Lean graphs"); the
outputs stay the PyTorch module's to about 1e-6.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import onnx
import onnxslim
import torch
from torch import nn

from danceanyway.nets import BeatPoseSynthesis, RepletionGenerator, TrajectoryPredictor

OPSET = 17
WEB_OPS = frozenset({
    "Add", "BatchNormalization", "Cast", "Concat", "Constant", "ConstantOfShape", "Conv", "Div", "Equal",
    "Expand", "Gather", "Gemm", "Identity", "LayerNormalization", "LeakyRelu", "MatMul", "Mul", "Pow",
    "ReduceMax", "ReduceMean", "ReduceSum", "Reshape", "Shape", "Slice", "Softmax", "Split", "Sqrt", "Squeeze", "Sub", "Tanh",
    "Transpose", "Unsqueeze", "Where",
})


@dataclass(frozen=True)
class TensorSpec:
    name: str
    dtype: str  # "float32" | "int64"
    shape: tuple[int | str, ...]  # "B" is the dynamic batch axis

    def to_dict(self) -> dict:
        return {"name": self.name, "dtype": self.dtype, "shape": list(self.shape)}

    def example(self, batch: int, generator: torch.Generator) -> torch.Tensor:
        dims = [batch if d == "B" else d for d in self.shape]
        if self.dtype == "int64":
            return torch.randint(0, 70, dims, generator=generator)
        return torch.randn(dims, generator=generator)


@dataclass(frozen=True)
class ModelSignature:
    inputs: tuple[TensorSpec, ...]
    outputs: tuple[TensorSpec, ...]


def signatures(bones: int, max_beats: int, window: int, seed: int, noise_bps: int, noise_rps: int) -> dict[str, ModelSignature]:
    f, i = "float32", "int64"
    return {
        "bps": ModelSignature(
            inputs=(TensorSpec("audio", f, ("B", window, 73)), TensorSpec("beat_frames", i, ("B", max_beats)),
                    TensorSpec("beat_mask", f, ("B", max_beats)), TensorSpec("seed_poses", f, ("B", seed, bones, 3)),
                    TensorSpec("seed_beat_mask", f, ("B", max_beats)), TensorSpec("noise", f, ("B", max_beats, noise_bps))),
            outputs=(TensorSpec("beat_poses", f, ("B", max_beats, bones, 3)),)),
        "rps": ModelSignature(
            inputs=(TensorSpec("audio", f, ("B", window, 73)), TensorSpec("poses", f, ("B", window, bones, 3)),
                    TensorSpec("pose_mask", f, ("B", window)), TensorSpec("noise", f, ("B", window, noise_rps))),
            outputs=(TensorSpec("poses_out", f, ("B", window, bones, 3)),)),
        "traj": ModelSignature(
            inputs=(TensorSpec("poses", f, ("B", window, bones, 3)),),
            outputs=(TensorSpec("root_disp", f, ("B", window, 3)),)),
    }


def model_signatures(bps: BeatPoseSynthesis, rps: RepletionGenerator) -> dict[str, ModelSignature]:
    c = bps.cfg
    return signatures(bps.bones, c.max_beats, c.window_frames, c.seed_frames, c.noise_dim, rps.cfg.noise_dim)


class RpsPosesOnly(nn.Module):
    """The generator without its latent output: the browser needs Û only."""

    def __init__(self, gen: RepletionGenerator) -> None:
        super().__init__()
        self.gen = gen

    def forward(self, audio: torch.Tensor, poses: torch.Tensor, pose_mask: torch.Tensor, noise: torch.Tensor) -> torch.Tensor:
        return self.gen(audio, poses, pose_mask, noise)[0]


def inference_module(name: str, net: nn.Module) -> nn.Module:
    return RpsPosesOnly(net) if name == "rps" else net


def export_onnx(module: nn.Module, signature: ModelSignature, path: Path, example: tuple[torch.Tensor, ...],
                slim: bool = True) -> None:
    """Export in eval mode with a dynamic batch axis on every input and output; `slim`:
    slim the graph (slim_graph) before it is checked."""
    module.eval()
    names = [t.name for t in signature.inputs + signature.outputs]
    path.parent.mkdir(parents=True, exist_ok=True)
    with torch.no_grad(), warnings.catch_warnings():
        warnings.simplefilter("ignore", torch.jit.TracerWarning)  # shape arithmetic on fixed axes
        torch.onnx.export(
            module, example, str(path), input_names=[t.name for t in signature.inputs],
            output_names=[t.name for t in signature.outputs], opset_version=OPSET,
            dynamic_axes={n: {0: "B"} for n in names}, do_constant_folding=True, dynamo=False,
        )
    if slim:
        slim_graph(path)
    _declare_output_shapes(path, signature)
    check_graph(path)


# Ops whose outputs get no inferred shape in a slimmed graph (slim_graph): with shapes on
# these outputs onnxruntime-web's WebGPU backend missed the fixture by 0.04-0.12, without
# them by 1.5e-6 (found by bisecting over the producing op; why, not traced).
SHAPE_ARITHMETIC_OPS = frozenset({"Cast", "Concat", "ConstantOfShape", "Equal", "Gather", "Shape", "Slice", "Unsqueeze"})


def slim_graph(path: Path) -> None:
    """Rewrite the graph at `path` slimmed (onnxslim) with inferred shapes: the same inputs,
    outputs and dynamic batch axis, fewer nodes. Deterministic, and a slimmed graph slims to itself."""
    slimmed = onnxslim.slim(onnx.load(str(path)))
    if not isinstance(slimmed, onnx.ModelProto):
        raise ValueError(f"{path.name}: onnxslim returned {type(slimmed).__name__}, not a model")
    # Inferred shapes (value_info) save onnxruntime-web most of a session's creation (three
    # sessions under Node: 0.91 s without, 0.49 s with), but on the outputs of the shape
    # arithmetic they put its WebGPU backend off by 0.04-0.12 on the fixture (WASM and
    # onnxruntime CPU were right): so ONNX's own inference, kept for every other op.
    del slimmed.graph.value_info[:]
    inferred = onnx.shape_inference.infer_shapes(slimmed)
    producer = {out: node.op_type for node in inferred.graph.node for out in node.output}
    kept = [v for v in inferred.graph.value_info if producer.get(v.name) not in SHAPE_ARITHMETIC_OPS]
    del inferred.graph.value_info[:]
    inferred.graph.value_info.extend(kept)
    onnx.save(inferred, str(path))


def _declare_output_shapes(path: Path, signature: ModelSignature) -> None:
    """Write the contract's output shapes into the graph; the exporter's own inference
    sometimes leaves a fixed axis symbolic (e.g. 'Mulroot_disp_dim_1' for 70)."""
    model = onnx.load(str(path))
    for value, spec in zip(model.graph.output, signature.outputs):
        dims = value.type.tensor_type.shape.dim
        for dim, want in zip(dims, spec.shape):
            if isinstance(want, str):
                dim.dim_param = want
            else:
                dim.dim_value = want
    onnx.save(model, str(path))


def graph_ops(path: Path) -> set[str]:
    return {node.op_type for node in onnx.load(str(path)).graph.node}


def check_graph(path: Path) -> None:
    """Fail if the graph is invalid or uses an op outside WEB_OPS."""
    model = onnx.load(str(path))
    onnx.checker.check_model(model)
    unsupported = graph_ops(path) - WEB_OPS
    if unsupported:
        raise ValueError(f"{path.name}: ops without a checked web kernel: {sorted(unsupported)}")
