"""Building blocks shared by the networks: feature normalization, audio encoders,
positional tables and pre-LN transformer blocks.

Written with plain MatMul / Softmax / LayerNorm / Conv so that the ONNX graphs use only
ops that onnxruntime-web's WASM and WebGPU backends run. Index gathers are done as
one-hot matrix products (Equal + Cast + MatMul) for the same reason.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import torch
from torch import nn

# Audio feature layout (ARCHITECTURE.md "Feature layout"): mfcc 0:20, Δ 20:40, ΔΔ 40:60,
# chroma_cens 60:72, onset_strength 72.
AUDIO_DIM = 73
MFCC_SLICE = (0, 60)
CHROMA_SLICE = (60, 72)
ONSET_INDEX = 72


class FeatureNorm(nn.Module):
    """(x − mean) / std with the statistics as buffers, so exported graphs take raw features."""

    def __init__(self, dim: int) -> None:
        super().__init__()
        self.register_buffer("mean", torch.zeros(dim))
        self.register_buffer("std", torch.ones(dim))

    def set_stats(self, mean: torch.Tensor, std: torch.Tensor) -> None:
        self.mean.copy_(torch.as_tensor(mean, dtype=torch.float32))
        self.std.copy_(torch.as_tensor(std, dtype=torch.float32).clamp_min(1e-6))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return (x - self.mean) / self.std


@dataclass
class AudioEncoderConfig:
    mfcc_dim: int = 32  # D_M
    chroma_dim: int = 4  # D_C: 4 for BPS, 6 for RPS
    hidden: int = 48
    kernel: int = 5
    use_onset: bool = True  # the MFCC encoder also sees the onset envelope


class ConvStack(nn.Module):
    """Time-aligned Conv1d + BatchNorm + LeakyReLU layers: (B, T, C_in) → (B, T, C_out)."""

    def __init__(self, c_in: int, hidden: int, c_out: int, kernel: int) -> None:
        super().__init__()
        pad = kernel // 2
        self.net = nn.Sequential(
            nn.Conv1d(c_in, hidden, kernel, padding=pad), nn.BatchNorm1d(hidden), nn.LeakyReLU(0.2),
            nn.Conv1d(hidden, c_out, kernel, padding=pad), nn.BatchNorm1d(c_out), nn.LeakyReLU(0.2),
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net(x.transpose(1, 2)).transpose(1, 2)


class AudioEncoder(nn.Module):
    """Raw 73-d features per 10 fps frame → [MFCC enc ‖ chroma enc] (B, T, D_M + D_C)."""

    def __init__(self, cfg: AudioEncoderConfig) -> None:
        super().__init__()
        self.cfg = cfg
        self.norm = FeatureNorm(AUDIO_DIM)
        mfcc_in = MFCC_SLICE[1] - MFCC_SLICE[0] + (1 if cfg.use_onset else 0)
        self.mfcc = ConvStack(mfcc_in, cfg.hidden, cfg.mfcc_dim, cfg.kernel)
        self.chroma = ConvStack(CHROMA_SLICE[1] - CHROMA_SLICE[0], cfg.hidden // 2, cfg.chroma_dim, cfg.kernel)

    @property
    def out_dim(self) -> int:
        return self.cfg.mfcc_dim + self.cfg.chroma_dim

    def forward(self, audio: torch.Tensor) -> torch.Tensor:
        a = self.norm(audio)  # (B, T, 73)
        mfcc = a[..., MFCC_SLICE[0]:MFCC_SLICE[1]]
        if self.cfg.use_onset:
            mfcc = torch.cat([mfcc, a[..., ONSET_INDEX:ONSET_INDEX + 1]], dim=-1)  # (B, T, 61)
        chroma = a[..., CHROMA_SLICE[0]:CHROMA_SLICE[1]]  # (B, T, 12)
        return torch.cat([self.mfcc(mfcc), self.chroma(chroma)], dim=-1)  # (B, T, D_M + D_C)


def sinusoid_table(length: int, dim: int) -> torch.Tensor:
    """Standard sinusoidal positional encodings (length, dim)."""
    pos = torch.arange(length, dtype=torch.float32)[:, None]
    freq = torch.exp(torch.arange(0, dim, 2, dtype=torch.float32) * (-math.log(10000.0) / dim))
    table = torch.zeros(length, dim)
    table[:, 0::2] = torch.sin(pos * freq)
    table[:, 1::2] = torch.cos(pos * freq[: dim // 2])
    return table


def one_hot(index: torch.Tensor, arange: torch.Tensor) -> torch.Tensor:
    """(…,) int64 indices → (…, L) float one-hot against a constant arange(L) buffer."""
    return (index.unsqueeze(-1) == arange).to(torch.float32)


def unit_bones(x: torch.Tensor, eps: float = 1e-8) -> torch.Tensor:
    """Normalize the last axis to unit length (…, 3)."""
    return x / torch.sqrt((x * x).sum(dim=-1, keepdim=True) + eps)


def hip_heading(pose: torch.Tensor, hips: tuple[int, int]) -> torch.Tensor:
    """(..., bones, 3) one frame's unit bones → (..., 2): the unit horizontal direction
    (x, z) of its hip line (left hip bone − right hip bone)."""
    left, right = hips
    line = pose[..., left, :] - pose[..., right, :]
    # + 1e-6 on x: a degenerate (vertical) hip line gives the identity turn, not NaN.
    # Written with Mul/ReduceSum/Sqrt/Div: ops that onnxruntime-web's kernels are checked for.
    flat = torch.cat([line[..., 0:1] + 1e-6, line[..., 2:3]], dim=-1)
    return flat / torch.sqrt((flat * flat).sum(dim=-1, keepdim=True))


def turn_about_up(v: torch.Tensor, heading: torch.Tensor, inverse: bool = False) -> torch.Tensor:
    """Rotate (..., 3) vectors about the vertical (y) axis taking `heading` (cos, sin in the
    x-z plane) onto +x, or back with inverse; heading (..., 2) broadcasts against v's
    leading dimensions."""
    c, s = heading[..., 0:1], heading[..., 1:2]
    if inverse:
        s = s * -1.0
    x, y, z = v[..., 0:1], v[..., 1:2], v[..., 2:3]
    return torch.cat([c * x + s * z, y, c * z - s * x], dim=-1)


def key_bias(key_mask: torch.Tensor) -> torch.Tensor:
    """(B, Tk) 1 = attend → additive attention bias (B, 1, 1, Tk)."""
    return ((1.0 - key_mask) * -1e4)[:, None, None, :]


@dataclass
class TransformerConfig:
    width: int = 64
    heads: int = 4
    blocks: int = 6
    mlp_ratio: int = 2
    dropout: float = 0.1


class Attention(nn.Module):
    def __init__(self, width: int, heads: int, dropout: float) -> None:
        super().__init__()
        if width % heads:
            raise ValueError(f"attention: width {width} is not divisible by {heads} heads")
        self.heads = heads
        self.q = nn.Linear(width, width)
        self.kv = nn.Linear(width, 2 * width)
        self.out = nn.Linear(width, width)
        self.drop = nn.Dropout(dropout)

    def forward(self, x: torch.Tensor, memory: torch.Tensor, bias: torch.Tensor | None) -> torch.Tensor:
        b, tq, c = x.shape
        h = self.heads
        q = self.q(x).reshape(b, tq, h, c // h).transpose(1, 2)  # (B, H, Tq, c/h)
        k, v = self.kv(memory).reshape(b, -1, 2, h, c // h).permute(2, 0, 3, 1, 4)  # (B, H, Tk, c/h) each
        scores = q @ k.transpose(-2, -1) * (1.0 / math.sqrt(c // h))  # (B, H, Tq, Tk)
        if bias is not None:
            scores = scores + bias
        att = self.drop(torch.softmax(scores, dim=-1))
        y = (att @ v).transpose(1, 2).reshape(b, tq, c)  # (B, Tq, C)
        return self.out(y)


class Block(nn.Module):
    """Pre-LN transformer block; with cross=True a decoder block (self, cross, MLP)."""

    def __init__(self, cfg: TransformerConfig, cross: bool) -> None:
        super().__init__()
        w = cfg.width
        self.ln1 = nn.LayerNorm(w)
        self.self_att = Attention(w, cfg.heads, cfg.dropout)
        self.ln_x = nn.LayerNorm(w) if cross else None
        self.ln_mem = nn.LayerNorm(w) if cross else None
        self.cross_att = Attention(w, cfg.heads, cfg.dropout) if cross else None
        self.ln2 = nn.LayerNorm(w)
        self.mlp = nn.Sequential(
            nn.Linear(w, cfg.mlp_ratio * w), nn.GELU(approximate="tanh"), nn.Linear(cfg.mlp_ratio * w, w)
        )
        self.drop = nn.Dropout(cfg.dropout)

    def forward(
        self,
        x: torch.Tensor,
        self_bias: torch.Tensor | None = None,
        memory: torch.Tensor | None = None,
        memory_bias: torch.Tensor | None = None,
    ) -> torch.Tensor:
        h = self.ln1(x)
        x = x + self.drop(self.self_att(h, h, self_bias))
        if self.cross_att is not None:
            x = x + self.drop(self.cross_att(self.ln_x(x), self.ln_mem(memory), memory_bias))
        return x + self.drop(self.mlp(self.ln2(x)))


class TransformerStack(nn.Module):
    """N blocks and a final LayerNorm; (B, T, W) → (B, T, W)."""

    def __init__(self, cfg: TransformerConfig, cross: bool = False) -> None:
        super().__init__()
        self.blocks = nn.ModuleList(Block(cfg, cross) for _ in range(cfg.blocks))
        self.ln = nn.LayerNorm(cfg.width)

    def forward(
        self,
        x: torch.Tensor,
        self_bias: torch.Tensor | None = None,
        memory: torch.Tensor | None = None,
        memory_bias: torch.Tensor | None = None,
    ) -> torch.Tensor:
        for block in self.blocks:
            x = block(x, self_bias, memory, memory_bias)
        return self.ln(x)
