"""Losses: pose, leg motion (thigh vs shin), randomized temporal contrastive, GAN, trajectory.

Every sequence loss takes a frame/beat mask (B, T): 1 = a real frame or beat. Δ terms
use successive pairs whose two members are both real.
"""
from __future__ import annotations

import torch
import torch.nn.functional as F


def _masked_mean(value: torch.Tensor, mask: torch.Tensor, per_sample: bool = False) -> torch.Tensor:
    """Mean of value (B, T, …) over the entries whose (B, T) mask is 1: a scalar, or (B,) per sample."""
    m = mask.reshape(mask.shape + (1,) * (value.dim() - mask.dim())).expand_as(value)
    if per_sample:
        dims = tuple(range(1, value.dim()))
        return (value * m).sum(dims) / m.sum(dims).clamp_min(1.0)
    return (value * m).sum() / m.sum().clamp_min(1.0)


def _delta(x: torch.Tensor, mask: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    return x[:, 1:] - x[:, :-1], mask[:, 1:] * mask[:, :-1]


def pose_loss(pred: torch.Tensor, target: torch.Tensor, mask: torch.Tensor, per_sample: bool = False) -> torch.Tensor:
    """SmoothL1(Û, U) + SmoothL1(ΔÛ, ΔU) over real frames; poses (B, T, bones, 3)."""
    loss = _masked_mean(F.smooth_l1_loss(pred, target, reduction="none"), mask, per_sample)
    dp, dm = _delta(pred, mask)
    dt, _ = _delta(target, mask)
    return loss + _masked_mean(F.smooth_l1_loss(dp, dt, reduction="none"), dm, per_sample)


def knee_bend(poses: torch.Tensor, legs: list[tuple[int, int]]) -> torch.Tensor:
    """k = 1 − cos(thigh, shin) per leg: (B, T, bones, 3) → (B, T, legs)."""
    thigh = poses[:, :, [a for a, _ in legs]]
    shin = poses[:, :, [b for _, b in legs]]
    return 1.0 - F.cosine_similarity(thigh, shin, dim=-1, eps=1e-6)


def leg_loss(pred: torch.Tensor, target: torch.Tensor, mask: torch.Tensor, legs: list[tuple[int, int]],
             per_sample: bool = False) -> torch.Tensor:
    """0.3·SmoothL1_β=5(k̂, k) + 0.7·SmoothL1_β=5(Δk̂, Δk), thigh compared with shin on both sides."""
    kp, kt = knee_bend(pred, legs), knee_bend(target, legs)
    level = _masked_mean(F.smooth_l1_loss(kp, kt, reduction="none", beta=5.0), mask, per_sample)
    dkp, dm = _delta(kp, mask)
    dkt, _ = _delta(kt, mask)
    motion = _masked_mean(F.smooth_l1_loss(dkp, dkt, reduction="none", beta=5.0), dm, per_sample)
    return 0.3 * level + 0.7 * motion


def reconstruction_loss(
    pred: torch.Tensor, target: torch.Tensor, mask: torch.Tensor, legs: list[tuple[int, int]], leg_weight: float,
    per_sample: bool = False,
) -> torch.Tensor:
    """The BPS loss (and RPS's λ_rec term): pose loss + leg_weight · leg loss (a scalar, or (B,) per sample)."""
    return pose_loss(pred, target, mask, per_sample) + leg_weight * leg_loss(pred, target, mask, legs, per_sample)


def best_of_draws(per_draw: torch.Tensor, relax: float, select: torch.Tensor | None = None) -> torch.Tensor:
    """(draws, B) losses of one batch under different noise draws → scalar.

    select (draws, B): scores that pick each window's draw instead of the losses themselves
    (the loss of the picked draw is still what trains).

    Each window is trained through the draw that came closest to it (the rest get the
    small weight `relax`, so no output region is left untrained): implicit maximum
    likelihood estimation (Li & Malik, 2018) / relaxed winner-takes-all. A plain
    regression loss makes a network ignore its noise and predict the average pose; this
    one rewards covering the data with the spread of the noise.
    """
    pick = (per_draw if select is None else select).argmin(dim=0)  # (B,)
    best = per_draw.gather(0, pick[None]).squeeze(0)
    return ((1.0 - relax) * best + relax * per_draw.mean(dim=0)).mean()


def segment_starts(frames: int, length: int, stride: int) -> torch.Tensor:
    """Starts s = 0, d, 2d, … with s + m ≤ frames."""
    return torch.arange(0, frames - length + 1, stride)


def _segments(x: torch.Tensor, starts: torch.Tensor, length: int) -> torch.Tensor:
    """(B, T, …) → (B, S, length·…) flattened segments at every start."""
    idx = starts[:, None] + torch.arange(length, device=x.device)[None, :]  # (S, m)
    return x[:, idx].reshape(x.shape[0], len(starts), -1)


def rtc_partners(target: torch.Tensor, n_index: torch.Tensor, starts: torch.Tensor, length: int) -> torch.Tensor:
    """n* per sample: the start x with |x − n| ≥ m whose GT segment is least similar (min |cos|).

    target (B, T, …) ground truth; n_index (B,) indices into starts. Returns (B,) indices
    into starts. Computed without gradient.
    """
    with torch.no_grad():
        seg = _segments(target, starts, length)  # (B, S, D)
        b = torch.arange(seg.shape[0], device=seg.device)
        anchor = seg[b, n_index]  # (B, D)
        sim = F.cosine_similarity(anchor[:, None], seg, dim=-1, eps=1e-8).abs()  # (B, S)
        far = (starts[None, :] - starts[n_index][:, None]).abs() >= length  # (B, S)
        if not bool(far.any(dim=1).all()):
            raise ValueError(f"rtc: a start has no segment {length} frames away; window too short")
        return sim.masked_fill(~far, float("inf")).argmin(dim=1)


def rtc_loss(
    latent: torch.Tensor,
    target: torch.Tensor,
    length: int,
    stride: int,
    generator: torch.Generator | None,
    randomized: bool = True,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Randomized temporal contrastive loss on the generator's latent Z (METHOD.md).

    latent (B, T, W), target (B, T, bones, 3). n is drawn fresh per sample each call
    (fixed to the first start with randomized=False, the '− rand.' ablation). Returns
    (loss, n_starts, partner_starts), the starts in frames.
    """
    frames = target.shape[1]
    starts = segment_starts(frames, length, stride).to(target.device)
    bsz = target.shape[0]
    if randomized:
        n_index = torch.randint(len(starts), (bsz,), generator=generator).to(target.device)
    else:
        n_index = torch.zeros(bsz, dtype=torch.int64, device=target.device)
    partner = rtc_partners(target, n_index, starts, length)
    b = torch.arange(bsz, device=target.device)
    seg = _segments(latent, starts, length)  # (B, S, m·W)
    loss = F.cosine_similarity(seg[b, n_index], seg[b, partner], dim=-1, eps=1e-8).abs().mean()
    return loss, starts[n_index], starts[partner]


def generator_adv_loss(fake_logit: torch.Tensor) -> torch.Tensor:
    """−log D(Û)."""
    return F.binary_cross_entropy_with_logits(fake_logit, torch.ones_like(fake_logit))


def discriminator_loss(real_logit: torch.Tensor, fake_logit: torch.Tensor) -> torch.Tensor:
    """−log D(U) − log(1 − D(Û))."""
    return (F.binary_cross_entropy_with_logits(real_logit, torch.ones_like(real_logit))
            + F.binary_cross_entropy_with_logits(fake_logit, torch.zeros_like(fake_logit)))


def trajectory_loss(pred: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """SmoothL1 on displacements and on their running sums; (B, T, 3) in std units."""
    return (F.smooth_l1_loss(pred, target)
            + F.smooth_l1_loss(torch.cumsum(pred, dim=1), torch.cumsum(target, dim=1)))
