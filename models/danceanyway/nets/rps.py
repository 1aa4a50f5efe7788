"""Repletion Pose Synthesis: the GAN generator that fills in every frame of a window,
and the discriminator that judges whole sequences.

Generator, all 70 frames in one parallel pass:
  tokens [audio ‖ pose enc(X) ‖ m ‖ noise] → Θ_R (encoder, 8 heads)          → E_R
  queries [X ‖ m] + positions, memory E_R → Φ_R^Z (decoder, 3 heads)         → Z
  queries Z + positions, memory Z         → Φ_R^U (decoder, 3 heads) → bones → Û

With residual_interpolation (our addition, for the CPU budget; off in the paper
config) the motion decoder predicts a correction to the linear interpolation of X
between its known frames, and starts as exactly that interpolation (zero-initialized
output layer): the network learns the motion between key poses, not how to copy them.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import torch
from torch import nn

from .graph import Skeleton
from .layers import (
    AudioEncoder, AudioEncoderConfig, TransformerConfig, TransformerStack, sinusoid_table, unit_bones,
)
from .pose_encoder import PoseEncoder, PoseEncoderConfig


@dataclass
class RpsConfig:
    window_frames: int = 70
    noise_dim: int = 16  # N_r
    audio: AudioEncoderConfig = field(default_factory=lambda: AudioEncoderConfig(chroma_dim=6))
    pose: PoseEncoderConfig = field(default_factory=PoseEncoderConfig)
    encoder: TransformerConfig = field(default_factory=lambda: TransformerConfig(width=72, heads=8, blocks=6))
    latent: TransformerConfig = field(default_factory=lambda: TransformerConfig(width=72, heads=3, blocks=8))
    motion: TransformerConfig = field(default_factory=lambda: TransformerConfig(width=72, heads=3, blocks=4))
    residual_interpolation: bool = False

    def __post_init__(self) -> None:
        widths = {self.encoder.width, self.latent.width, self.motion.width}
        if len(widths) != 1:
            raise ValueError(f"rps: the three transformers must share one width, got {sorted(widths)}")


class RepletionGenerator(nn.Module):
    def __init__(self, skeleton: Skeleton, cfg: RpsConfig) -> None:
        super().__init__()
        self.cfg = cfg
        self.bones = skeleton.num_bones
        w = cfg.encoder.width
        self.audio_enc = AudioEncoder(cfg.audio)
        self.pose_enc = PoseEncoder(skeleton, cfg.pose)
        self.token = nn.Linear(self.audio_enc.out_dim + cfg.pose.out_dim + 1 + cfg.noise_dim, w)
        self.query = nn.Linear(self.bones * 3 + 1, w)
        self.register_buffer("pos_table", sinusoid_table(cfg.window_frames, w))  # (T, W)
        self.encoder = TransformerStack(cfg.encoder)  # Θ_R
        self.latent_decoder = TransformerStack(cfg.latent, cross=True)  # Φ_R^Z
        self.motion_decoder = TransformerStack(cfg.motion, cross=True)  # Φ_R^U
        self.out = nn.Linear(w, self.bones * 3)
        t = cfg.window_frames
        frame = torch.arange(t, dtype=torch.float32)
        self.register_buffer("frame", frame)  # (T,)
        self.register_buffer("at_or_before", (frame[None, :] <= frame[:, None]).float())  # (T, T): s ≤ t
        if cfg.residual_interpolation:
            nn.init.zeros_(self.out.weight)
            nn.init.zeros_(self.out.bias)

    def interpolate(self, poses: torch.Tensor, pose_mask: torch.Tensor) -> torch.Tensor:
        """Linear interpolation of X between its known frames, held beyond the first and
        last: (B, T, bones, 3), (B, T) → (B, T, bones·3). Only Mul/ReduceMax/Equal/MatMul."""
        b, t = pose_mask.shape
        s = self.frame  # (T,) frame index of the key candidates
        before = self.at_or_before[None] * pose_mask[:, None, :]  # (B, T, T): known s ≤ t
        after = self.at_or_before.transpose(0, 1)[None] * pose_mask[:, None, :]  # known s ≥ t
        prev = ((s + 1) * before).amax(dim=-1) - 1  # (B, T), −1 if none
        nxt = t - ((t - s) * after).amax(dim=-1)  # (B, T), T if none
        has_prev, has_next = before.amax(dim=-1), after.amax(dim=-1)
        span = nxt - prev
        toward_next = (s - prev) / (span + (span == 0).float())  # 0 on a known frame
        w_next = has_next * (has_prev * toward_next + (1 - has_prev))
        w_prev = has_prev * (1 - has_next * toward_next)
        weights = (w_prev.unsqueeze(-1) * (s == prev.unsqueeze(-1)).float()
                   + w_next.unsqueeze(-1) * (s == nxt.unsqueeze(-1)).float())  # (B, T, T)
        return weights @ poses.reshape(b, t, -1)

    def forward(
        self,
        audio: torch.Tensor,  # (B, T, 73) raw features
        poses: torch.Tensor,  # (B, T, bones, 3) X: seed + beat poses, zeros elsewhere
        pose_mask: torch.Tensor,  # (B, T) m: 1 where X holds a pose
        noise: torch.Tensor,  # (B, T, N_r)
    ) -> tuple[torch.Tensor, torch.Tensor]:
        b, t = pose_mask.shape
        m = pose_mask.unsqueeze(-1)  # (B, T, 1)
        pos = self.pos_table[:t]  # (T, W)
        tokens = torch.cat([self.audio_enc(audio), self.pose_enc(poses), m, noise], dim=-1)
        memory = self.encoder(self.token(tokens) + pos)  # E_R (B, T, W)
        queries = self.query(torch.cat([poses.reshape(b, t, -1), m], dim=-1)) + pos  # (B, T, W)
        z = self.latent_decoder(queries, memory=memory)  # Z (B, T, W)
        u = self.out(self.motion_decoder(z + pos, memory=z))  # (B, T, bones·3)
        if self.cfg.residual_interpolation:
            u = u + self.interpolate(poses, pose_mask)
        return unit_bones(u.reshape(b, t, self.bones, 3)), z  # Û (B, T, bones, 3), Z


@dataclass
class DiscriminatorConfig:
    window_frames: int = 70
    pose: PoseEncoderConfig = field(default_factory=PoseEncoderConfig)
    gru_hidden: int = 32
    frame_hidden: int = 8
    # How the per-frame outputs become one logit. "flatten": one FC over all T·frame_hidden
    # values, so D weighs each window position separately; trained against it, our
    # generator learned position-locked bursts at frames 65–69 (where D found the fakes:
    # the interpolation holds the last beat pose there) that no reconstruction loss wanted,
    # and a 0.7-unit jump between frames 67 and 68 on every window (MODEL_CARD.md). "mean":
    # the per-frame FC features averaged over time, then FC → the same judgement at every
    # position. Pickled configs from before this field read "flatten", their own readout.
    readout: str = "flatten"

    def __post_init__(self) -> None:
        if self.readout not in ("flatten", "mean"):
            raise ValueError(f"discriminator readout should be 'flatten' or 'mean', got {self.readout!r}")


class Discriminator(nn.Module):
    """Pose encoder → bidirectional GRU outputs → FC → one logit per sequence (B,).

    forward returns the logit; sigmoid(logit) is D(U). Losses use the logit with
    BCE-with-logits, which is −log D and −log(1 − D) computed stably.
    """

    def __init__(self, skeleton: Skeleton, cfg: DiscriminatorConfig) -> None:
        super().__init__()
        self.cfg = cfg
        self.pose_enc = PoseEncoder(skeleton, cfg.pose)
        self.gru = nn.GRU(cfg.pose.out_dim, cfg.gru_hidden, batch_first=True, bidirectional=True)
        self.frame_fc = nn.Sequential(nn.Linear(2 * cfg.gru_hidden, cfg.frame_hidden), nn.LeakyReLU(0.2))
        pooled = getattr(cfg, "readout", "flatten") == "mean"
        self.pooled = pooled
        self.seq_fc = nn.Linear(cfg.frame_hidden if pooled else cfg.window_frames * cfg.frame_hidden, 1)

    def forward(self, poses: torch.Tensor) -> torch.Tensor:
        b = poses.shape[0]
        h, _ = self.gru(self.pose_enc(poses))  # (B, T, 2H): every step's output, not the last state
        f = self.frame_fc(h)  # (B, T, frame_hidden)
        return self.seq_fc(f.mean(dim=1) if self.pooled else f.reshape(b, -1)).squeeze(-1)  # (B,)
