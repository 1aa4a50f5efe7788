"""Trajectory predictor: unit bone vectors → root displacement per frame.

Pose encoder → transformer encoder (4 heads) → transformer decoder (1 head) with a
causal self-attention mask and cross-attention to the encoder.

- autoregressive=False (shipped): all frames in one pass; the decoder's queries are the
  frames' own pose features, so there is no 70-step loop in the browser (the
  non-autoregressive variant METHOD.md allows).
- autoregressive=True (the paper's, for comparison; not exported): the queries also
  carry the previous frame's displacement, teacher-forced in training and fed back
  one frame at a time at inference.
The model card compares the two on root error and foot sliding.

canonical_heading (our addition, off in every preset): the window is turned about the
vertical axis so that its first frame's hip line points along +x, the displacements are
predicted in that frame and turned back, so the prediction is exactly equivariant to the
dancer's facing. Trained like the shipped predictor it did not move the root faster
(val, ground-truth poses in: 0.31 m/s against 0.32, the data 0.52; MODEL_CARD.md).

Displacements are predicted in units of the training data's
per-axis std (a buffer) and returned in metres per frame; frame 0 is zero by
definition.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import torch
from torch import nn

from .graph import Skeleton
from .layers import TransformerConfig, TransformerStack, hip_heading, sinusoid_table, turn_about_up
from .pose_encoder import PoseEncoder, PoseEncoderConfig


@dataclass
class TrajConfig:
    window_frames: int = 70
    pose: PoseEncoderConfig = field(default_factory=PoseEncoderConfig)
    encoder: TransformerConfig = field(default_factory=lambda: TransformerConfig(width=64, heads=4, blocks=6))
    decoder: TransformerConfig = field(default_factory=lambda: TransformerConfig(width=64, heads=1, blocks=8))
    autoregressive: bool = False
    canonical_heading: bool = False


class TrajectoryPredictor(nn.Module):
    def __init__(self, skeleton: Skeleton, cfg: TrajConfig) -> None:
        super().__init__()
        if cfg.encoder.width != cfg.decoder.width:
            raise ValueError("traj: encoder and decoder must share one width")
        if cfg.canonical_heading and cfg.autoregressive:
            raise ValueError("traj: canonical_heading is implemented for the non-autoregressive decoder only")
        self.cfg = cfg
        self.hips = (skeleton.bone_of("left_hip"), skeleton.bone_of("right_hip"))
        t, w = cfg.window_frames, cfg.encoder.width
        self.pose_enc = PoseEncoder(skeleton, cfg.pose)
        self.enc_in = nn.Linear(cfg.pose.out_dim, w)
        self.dec_in = nn.Linear(cfg.pose.out_dim, w)
        self.prev_in = nn.Linear(3, w) if cfg.autoregressive else None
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

    def forward_normalized(self, poses: torch.Tensor, teacher: torch.Tensor | None = None) -> torch.Tensor:
        """(B, T, bones, 3) → displacements in std units (B, T, 3), frame 0 zero; T = window.

        teacher (B, T, 3), std units: the true displacements for teacher forcing
        (autoregressive only); without it the autoregressive model feeds back its own.
        """
        feat = self.pose_enc(poses)  # (B, T, D_P)
        memory = self.encoder(self.enc_in(feat) + self.pos_table)  # (B, T, W)
        queries = self.dec_in(feat) + self.pos_table  # (B, T, W)
        if self.prev_in is None:
            y = self.decoder(queries, self_bias=self.causal_bias, memory=memory)
            return self.out(y) * self.first_zero  # (B, T, 3)
        if teacher is not None:
            return self._decode_after(queries, memory, teacher)
        disp = torch.zeros(poses.shape[0], poses.shape[1], 3, device=poses.device)
        for t in range(1, poses.shape[1]):  # frame t sees displacements < t only (causal mask)
            disp[:, t] = self._decode_after(queries, memory, disp)[:, t]
        return disp

    def _decode_after(self, queries: torch.Tensor, memory: torch.Tensor, disp: torch.Tensor) -> torch.Tensor:
        previous = torch.cat([torch.zeros_like(disp[:, :1]), disp[:, :-1]], dim=1)  # r_{t−1}, r_{−1} = 0
        y = self.decoder(queries + self.prev_in(previous), self_bias=self.causal_bias, memory=memory)
        return self.out(y) * self.first_zero

    def forward(self, poses: torch.Tensor, teacher: torch.Tensor | None = None) -> torch.Tensor:
        """(B, T, bones, 3) → (B, T, 3) metres/frame; teacher (B, T, 3) in metres/frame."""
        if self.cfg.canonical_heading:
            h = hip_heading(poses[:, :1], self.hips)  # (B, 1, 2)
            local = turn_about_up(poses, h.unsqueeze(2))  # (B, T, bones, 3), frame 0 faces alike
            # Horizontal axes mix under the turn: one scale for both (their RMS std).
            hstd = ((self.disp_std[0] ** 2 + self.disp_std[2] ** 2) / 2).sqrt()
            scale = torch.stack([hstd, self.disp_std[1], hstd])
            return turn_about_up(self.forward_normalized(local) * scale, h, inverse=True)
        scaled = None if teacher is None else teacher / self.disp_std
        return self.forward_normalized(poses, scaled) * self.disp_std
