"""Beat Pose Synthesis: the poses at the music's beat frames, all beats in one pass.

One token per beat slot: [audio features at the beat ‖ seed pose features (or zeros) ‖
seed mask ‖ noise], projected to the transformer width, plus a positional encoding of
the beat's frame index (beats are irregularly spaced). Padded beat slots are masked out
of attention; their outputs are meaningless and ignored downstream.

With residual_seed (our addition, on in the CPU config) the network predicts a
correction to an anchor pose: the seed pose itself for beats inside the seed, the last
seed frame for later beats; the output layer starts at zero, so training starts from
"hold the seed". Without it, on our 28 training sequences BPS memorized the training
dances and its first beats after the seed were farther from the truth than the seed's
last frame (mean bone error 0.77 vs 0.51 on val), which shows as a jump every window.

With canonical_heading (our addition) the seed is turned about the vertical axis so that
its last frame's hip line points along +x, and the beat poses are turned back: BPS is
then exactly equivariant to the dancer's facing instead of learning it from 28 sequences.
Off in every preset: its val loss was lower and its dances stiller (MODEL_CARD.md).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import torch
from torch import nn

from .graph import Skeleton
from .layers import (
    AudioEncoder, AudioEncoderConfig, TransformerConfig, TransformerStack,
    hip_heading, key_bias, one_hot, sinusoid_table, turn_about_up, unit_bones,
)
from .pose_encoder import PoseEncoder, PoseEncoderConfig


@dataclass
class BpsConfig:
    window_frames: int = 70
    seed_frames: int = 20
    max_beats: int = 20
    noise_dim: int = 30  # N_b, as the authors' code
    audio: AudioEncoderConfig = field(default_factory=lambda: AudioEncoderConfig(chroma_dim=4))
    pose: PoseEncoderConfig = field(default_factory=PoseEncoderConfig)
    transformer: TransformerConfig = field(default_factory=lambda: TransformerConfig(width=64, heads=4, blocks=6))
    residual_seed: bool = False
    canonical_heading: bool = False
    # Key poses per beat interval (our addition): 1 = at the beats (the paper's); 2 = also
    # half-way between each two beats (eval/generate.py key_frames), so RPS fills shorter
    # gaps. Plain interpolation of the true key poses keeps 0.63× the cha-cha's joint speed
    # with keys at the beats and 0.85× with half beats too (val). Needs max_beats ≥ 2·20 − 1.
    key_subdivision: int = 1


class BeatPoseSynthesis(nn.Module):
    def __init__(self, skeleton: Skeleton, cfg: BpsConfig) -> None:
        super().__init__()
        self.cfg = cfg
        self.bones = skeleton.num_bones
        self.hips = (skeleton.bone_of("left_hip"), skeleton.bone_of("right_hip"))
        w = cfg.transformer.width
        self.audio_enc = AudioEncoder(cfg.audio)
        self.pose_enc = PoseEncoder(skeleton, cfg.pose)
        token_dim = self.audio_enc.out_dim + cfg.pose.out_dim + 1 + cfg.noise_dim
        self.token = nn.Linear(token_dim, w)
        self.register_buffer("pos_table", sinusoid_table(cfg.window_frames, w))  # (T, W)
        self.register_buffer("window_range", torch.arange(cfg.window_frames))
        self.register_buffer("seed_range", torch.arange(cfg.seed_frames))
        self.encoder = TransformerStack(cfg.transformer)
        self.out = nn.Linear(w, self.bones * 3)
        if cfg.residual_seed:
            nn.init.zeros_(self.out.weight)
            nn.init.zeros_(self.out.bias)

    def forward(
        self,
        audio: torch.Tensor,  # (B, T, 73) raw features
        beat_frames: torch.Tensor,  # (B, K) int64 frame index in the window, padding 0
        beat_mask: torch.Tensor,  # (B, K) 1 = real beat
        seed_poses: torch.Tensor,  # (B, T_S, bones, 3) the seed frames
        seed_beat_mask: torch.Tensor,  # (B, K) 1 = this beat carries a seed pose (frame < T_S)
        noise: torch.Tensor,  # (B, K, N_b)
    ) -> torch.Tensor:
        b, k = beat_frames.shape
        heading = None
        if getattr(self.cfg, "canonical_heading", False):  # older pickled configs: off
            heading = hip_heading(seed_poses[:, -1:], self.hips).unsqueeze(2)  # (B, 1, 1, 2)
            seed_poses = turn_about_up(seed_poses, heading)
        at_beat = one_hot(beat_frames, self.window_range) * beat_mask.unsqueeze(-1)  # (B, K, T)
        audio_at_beat = at_beat @ self.audio_enc(audio)  # (B, K, D_M + D_C)
        at_seed = one_hot(beat_frames, self.seed_range) * seed_beat_mask.unsqueeze(-1)  # (B, K, T_S)
        seed_feat = at_seed @ self.pose_enc(seed_poses)  # (B, K, D_P), zeros for non-seed beats
        tokens = torch.cat([audio_at_beat, seed_feat, seed_beat_mask.unsqueeze(-1), noise], dim=-1)
        x = self.token(tokens) + at_beat @ self.pos_table  # (B, K, W)
        x = self.encoder(x, self_bias=key_bias(beat_mask))  # (B, K, W)
        out = self.out(x)  # (B, K, bones·3)
        if self.cfg.residual_seed:
            seed = seed_poses.reshape(b, seed_poses.shape[1], -1)  # (B, T_S, bones·3)
            anchor = at_seed @ seed + (1.0 - seed_beat_mask).unsqueeze(-1) * seed[:, -1:]  # (B, K, bones·3)
            out = out + anchor
        poses = unit_bones(out.reshape(b, k, self.bones, 3))  # (B, K, bones, 3)
        return poses if heading is None else turn_about_up(poses, heading, inverse=True)


class BeatDiscriminator(nn.Module):
    """Training only (loss.bps_adv_weight): real or generated, judged from a window's beat
    poses (B, K, bones, 3) and its beat mask (B, K). Each beat is turned to face +x (its hip
    line), so the body's configuration is judged, not its facing; its features are the
    turned pose and the change from the previous beat in the same turn (zero for the first),
    through a per-beat MLP, averaged over the real beats → one logit (B,). BPS trained on
    reconstruction alone predicts average poses: this term asks for poses like the data's."""

    def __init__(self, skeleton: Skeleton, hidden: int = 128) -> None:
        super().__init__()
        self.hips = (skeleton.bone_of("left_hip"), skeleton.bone_of("right_hip"))
        d = 2 * skeleton.num_bones * 3 + 1
        self.mlp = nn.Sequential(nn.Linear(d, hidden), nn.LeakyReLU(0.2), nn.Linear(hidden, hidden),
                                 nn.LeakyReLU(0.2), nn.Linear(hidden, 1))

    def forward(self, poses: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        heading = hip_heading(poses, self.hips).unsqueeze(-2)  # (B, K, 1, 2)
        turned = turn_about_up(poses, heading)
        previous = torch.cat([poses[:, :1], poses[:, :-1]], dim=1)
        has_previous = torch.cat([torch.zeros_like(mask[:, :1]), mask[:, :-1] * mask[:, 1:]], dim=1)
        change = turn_about_up(poses - previous, heading) * has_previous[..., None, None]
        b, k = mask.shape
        x = torch.cat([turned.reshape(b, k, -1), change.reshape(b, k, -1), has_previous[..., None]], dim=-1)
        per_beat = self.mlp(x).squeeze(-1)  # (B, K)
        return (per_beat * mask).sum(dim=1) / mask.sum(dim=1).clamp_min(1.0)
