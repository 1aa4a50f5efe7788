"""Pose, leg-motion (thigh vs shin), GAN and trajectory losses."""
import math

import torch

from danceanyway.nets import Skeleton
from danceanyway.train.losses import (
    best_of_draws, discriminator_loss, generator_adv_loss, knee_bend, leg_loss, pose_loss, reconstruction_loss,
    trajectory_loss,
)

torch.set_num_threads(1)
LEGS = Skeleton.canonical().leg_bones()


def _poses(seed: int, t: int = 10) -> torch.Tensor:
    g = torch.Generator().manual_seed(seed)
    p = torch.randn(2, t, 22, 3, generator=g)
    return p / p.norm(dim=-1, keepdim=True)


def test_pose_loss_zero_on_identity_and_ignores_masked_frames() -> None:
    u = _poses(0)
    mask = torch.ones(2, 10)
    assert pose_loss(u, u, mask).item() == 0.0
    other = _poses(1)
    assert pose_loss(other, u, mask).item() > 0.01
    mask[:, 7] = 0.0
    changed = u.clone()
    changed[:, 7] = other[:, 7]
    assert pose_loss(changed, u, mask).item() == 0.0  # frame 7 and its two Δ pairs are masked out


def test_knee_bend() -> None:
    u = torch.zeros(1, 1, 22, 3)
    (rt, rs), (lt, ls) = LEGS
    u[..., rt, 1] = u[..., rs, 1] = -1.0  # straight right leg
    u[..., lt, 1] = -1.0
    u[..., ls, 2] = 1.0  # left shin at a right angle to the thigh
    assert torch.allclose(knee_bend(u, LEGS), torch.tensor([[[0.0, 1.0]]]), atol=1e-6)


def test_leg_loss_compares_thigh_with_shin() -> None:
    """Same thighs, different knee bends over time: a thigh-vs-thigh loss would be 0."""
    t = 6
    target = torch.zeros(1, t, 22, 3)
    target[..., 1] = -1.0  # every bone points down
    pred = target.clone()
    angle = torch.linspace(0, math.pi / 2, t)
    for _, shin in LEGS:
        target[0, :, shin] = torch.stack([torch.zeros(t), -torch.cos(angle), torch.sin(angle)], dim=-1)
    mask = torch.ones(1, t)
    assert leg_loss(pred, target, mask, LEGS).item() > 0.01
    assert leg_loss(target, target, mask, LEGS).item() == 0.0


def test_gan_losses() -> None:
    confident = torch.tensor([8.0, 9.0])
    assert discriminator_loss(confident, -confident).item() < 1e-3
    assert discriminator_loss(-confident, confident).item() > 10
    assert torch.allclose(generator_adv_loss(torch.zeros(3)), torch.tensor(math.log(2.0)))


def test_trajectory_loss_sees_drift() -> None:
    target = torch.zeros(1, 70, 3)
    biased = target + 0.01  # tiny per-frame error, large accumulated path error
    assert trajectory_loss(biased, target).item() > 10 * torch.nn.functional.smooth_l1_loss(biased, target).item()


def test_per_sample_reconstruction_loss() -> None:
    """Per window: each is its own loss (masked frames left out), and with equal masks the
    batch loss is their mean."""
    u, other = _poses(0), _poses(1)
    mask = torch.ones(2, 10)
    pred = torch.stack([u[0], other[1]])  # window 0 exact, window 1 wrong
    per = reconstruction_loss(pred, u, mask, LEGS, 0.3, per_sample=True)
    assert per.shape == (2,) and per[0].item() == 0.0 and per[1].item() > 0.01
    assert torch.allclose(per.mean(), reconstruction_loss(pred, u, mask, LEGS, 0.3))
    alone = reconstruction_loss(pred[1:], u[1:], mask[1:], LEGS, 0.3)
    assert torch.allclose(per[1], alone)
    mask[1, 5:] = 0.0
    changed = pred.clone()
    changed[1, 5:] = u[1, 5:] * -1.0
    masked = reconstruction_loss(changed, u, mask, LEGS, 0.3, per_sample=True)
    assert torch.allclose(masked, reconstruction_loss(pred, u, mask, LEGS, 0.3, per_sample=True))


def test_best_of_draws_trains_through_the_closest_draw() -> None:
    per_draw = torch.tensor([[1.0, 5.0], [3.0, 2.0], [4.0, 6.0]], requires_grad=True)  # (draws, B)
    assert best_of_draws(per_draw, 0.0).item() == 1.5  # mean over windows of (1, 2)
    relaxed = best_of_draws(per_draw, 0.1)
    assert torch.allclose(relaxed, torch.tensor(0.9 * 1.5 + 0.1 * (8 / 3 + 13 / 3) / 2))
    relaxed.backward()
    g = per_draw.grad
    # The winner of each window gets (1 − relax) / B + relax / (draws · B); the others relax / (draws · B).
    small, big = 0.1 / 6, 0.9 / 2 + 0.1 / 6
    assert torch.allclose(g, torch.tensor([[big, small], [small, big], [small, small]]))


def test_best_of_draws_can_pick_by_other_scores() -> None:
    """select: another score picks each window's draw; the picked draw's loss trains."""
    per_draw = torch.tensor([[1.0, 5.0], [3.0, 2.0]], requires_grad=True)
    select = torch.tensor([[9.0, 0.0], [0.0, 9.0]])  # picks draw 1 for window 0, draw 0 for window 1
    loss = best_of_draws(per_draw, 0.0, select)
    assert loss.item() == (3.0 + 5.0) / 2
    loss.backward()
    assert torch.equal(per_draw.grad, torch.tensor([[0.0, 0.5], [0.5, 0.0]]))
