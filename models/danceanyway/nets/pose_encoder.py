"""Pose encoder (after Speech2AffectiveGestures): spatial-temporal graph convolutions
over the joint graph, then over the body-part graph, then a temporal Conv1d to D_P.

Node features: each joint carries the unit vector of the bone that ends at it (the
root carries zeros). Adjacency within 2 hops, partitioned self / closer / farther with
respect to the root (ST-GCN's 'spatial' strategy), with learnable edge importance.
"""
from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import nn

from .graph import Skeleton, joint_graph, part_graph, part_pooling


@dataclass
class PoseEncoderConfig:
    joint_channels: tuple[int, ...] = (32, 32)
    part_channels: int = 32
    out_dim: int = 16  # D_P
    temporal_kernel: int = 5
    batch_norm: bool = True


class GraphConvBlock(nn.Module):
    """(B, C_in, T, V) → (B, C_out, T, V): partitioned graph conv, temporal conv, residual."""

    def __init__(self, adjacency: torch.Tensor, c_in: int, c_out: int, kernel: int, batch_norm: bool) -> None:
        super().__init__()
        k, v, _ = adjacency.shape
        self.partitions = k
        self.register_buffer("adjacency", adjacency)  # (K, V, V)
        self.importance = nn.Parameter(torch.ones(k, v, v))
        self.spatial = nn.Conv2d(c_in, c_out * k, kernel_size=1)
        norm = (lambda c: nn.BatchNorm2d(c)) if batch_norm else (lambda c: nn.Identity())
        self.temporal = nn.Sequential(
            norm(c_out), nn.LeakyReLU(0.2),
            nn.Conv2d(c_out, c_out, kernel_size=(kernel, 1), padding=(kernel // 2, 0)), norm(c_out),
        )
        self.residual = nn.Identity() if c_in == c_out else nn.Sequential(nn.Conv2d(c_in, c_out, 1), norm(c_out))
        self.act = nn.LeakyReLU(0.2)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        b, _, t, v = x.shape
        k = self.partitions
        y = self.spatial(x).reshape(b, k, -1, t, v)  # (B, K, C, T, V)
        y = y.permute(0, 2, 3, 1, 4).reshape(b, -1, t, k * v)  # (B, C, T, K·V)
        y = y @ (self.adjacency * self.importance).reshape(k * v, v)  # (B, C, T, V): Σ_k y_k A_k
        return self.act(self.temporal(y) + self.residual(x))


class PoseEncoder(nn.Module):
    """Unit bone vectors (B, T, bones, 3) → per-frame features (B, T, D_P)."""

    def __init__(self, skeleton: Skeleton, cfg: PoseEncoderConfig) -> None:
        super().__init__()
        self.cfg = cfg
        self.register_buffer("joint_of_bone", torch.tensor(skeleton.joint_of_bone_map(), dtype=torch.int64))
        self.register_buffer("pool", torch.from_numpy(part_pooling(skeleton)))  # (J, P)
        a_joint = torch.from_numpy(joint_graph(skeleton))
        a_part = torch.from_numpy(part_graph())
        blocks, c = [], 3
        for width in cfg.joint_channels:
            blocks.append(GraphConvBlock(a_joint, c, width, cfg.temporal_kernel, cfg.batch_norm))
            c = width
        self.joint_blocks = nn.ModuleList(blocks)
        self.part_block = GraphConvBlock(a_part, c, cfg.part_channels, cfg.temporal_kernel, cfg.batch_norm)
        parts = a_part.shape[-1]
        self.head = nn.Conv1d(cfg.part_channels * parts, cfg.out_dim, kernel_size=3, padding=1)

    def forward(self, bones: torch.Tensor) -> torch.Tensor:
        b, t = bones.shape[:2]
        padded = torch.cat([torch.zeros_like(bones[:, :, :1]), bones], dim=2)  # (B, T, 1 + bones, 3)
        x = padded[:, :, self.joint_of_bone].permute(0, 3, 1, 2)  # (B, 3, T, J)
        for block in self.joint_blocks:
            x = block(x)  # (B, C, T, J)
        x = self.part_block(x @ self.pool)  # (B, C, T, P)
        x = x.permute(0, 1, 3, 2).reshape(b, -1, t)  # (B, C·P, T)
        return self.head(x).transpose(1, 2)  # (B, T, D_P)
