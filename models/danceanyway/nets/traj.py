"""Trajectory predictor: unit bone vectors → root displacement per frame.

Pose encoder → transformer encoder (4 heads) → transformer decoder (1 head) with a
causal self-attention mask and cross-attention to the encoder. We decode all frames in
one pass: the decoder's queries are the frames' own pose features, not the previously
predicted displacements, so there is no 70-step loop in the browser (the
non-autoregressive variant METHOD.md allows; the model card reports its root error
and foot sliding). Displacements are predicted in units of the training data's
per-axis std (a buffer) and returned in metres per frame; frame 0 is zero by
definition.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import torch
from torch import nn

from .graph import Skeleton
from .layers import TransformerConfig, TransformerStack, sinusoid_table
from .pose_encoder import PoseEncoder, PoseEncoderConfig


@dataclass
class TrajConfig:
    window_frames: int = 70
    pose: PoseEncoderConfig = field(default_factory=PoseEncoderConfig)
    encoder: TransformerConfig = field(default_factory=lambda: TransformerConfig(width=64, heads=4, blocks=6))
    decoder: TransformerConfig = field(default_factory=lambda: TransformerConfig(width=64, heads=1, blocks=8))


class TrajectoryPredictor(nn.Module):
    def __init__(self, skeleton: Skeleton, cfg: TrajConfig) -> None:
        super().__init__()
        if cfg.encoder.width != cfg.decoder.width:
            raise ValueError("traj: encoder and decoder must share one width")
        self.cfg = cfg
        t, w = cfg.window_frames, cfg.encoder.width
        self.pose_enc = PoseEncoder(skeleton, cfg.pose)
        self.enc_in = nn.Linear(cfg.pose.out_dim, w)
        self.dec_in = nn.Linear(cfg.pose.out_dim, w)
        self.register_buffer("pos_table", sinusoid_table(t, w))  # (T, W)
        causal = torch.tril(torch.ones(t, t))
        self.register_buffer("causal_bias", ((1.0 - causal) * -1e4)[None, None])  # (1, 1, T, T)
        first_zero = torch.ones(t, 1)
        first_zero[0] = 0.0
        self.register_buffer("first_zero", first_zero)  # (T, 1)
        self.register_buffer("disp_std", torch.ones(3))  # metres/frame per axis, set from data
        self.encoder = TransformerStack(cfg.encoder)
        self.decoder = TransformerStack(cfg.decoder, cross=True)
        self.out = nn.Linear(w, 3)

    def set_stats(self, disp_std: torch.Tensor) -> None:
        self.disp_std.copy_(torch.as_tensor(disp_std, dtype=torch.float32).clamp_min(1e-5))

    def forward_normalized(self, poses: torch.Tensor) -> torch.Tensor:
        """(B, T, bones, 3) → displacements in std units (B, T, 3), frame 0 zero; T = window."""
        feat = self.pose_enc(poses)  # (B, T, D_P)
        memory = self.encoder(self.enc_in(feat) + self.pos_table)  # (B, T, W)
        y = self.decoder(self.dec_in(feat) + self.pos_table, self_bias=self.causal_bias, memory=memory)
        return self.out(y) * self.first_zero  # (B, T, 3)

    def forward(self, poses: torch.Tensor) -> torch.Tensor:
        return self.forward_normalized(poses) * self.disp_std  # (B, T, 3) metres/frame
