"""The discriminator's augmentation (train/augment.py) and R1: what they do to a window,
and an RPS training step with them switched on."""
from pathlib import Path

import pytest
import torch

from danceanyway.data import skeleton as canon
from danceanyway.nets import Skeleton
from danceanyway.train import loop
from danceanyway.train.augment import MotionAugment, r1_penalty
from danceanyway.train.configs import tiny
from danceanyway.train.data import load_dataset
from danceanyway.train.synthetic import write_synthetic_dataset

torch.set_num_threads(1)


def _unit_windows(b: int = 6, t: int = 30) -> torch.Tensor:
    g = torch.Generator().manual_seed(3)
    x = torch.randn(b, t, canon.NUM_JOINTS - 1, 3, generator=g)
    return x / x.norm(dim=-1, keepdim=True)


def test_augment_mirrors_turns_and_cuts_and_keeps_unit_bones() -> None:
    sk = Skeleton.canonical()
    aug = MotionAugment(sk, shift=5)
    x = _unit_windows()
    y = aug(x, torch.Generator().manual_seed(0))
    assert y.shape == (6, 25) + x.shape[2:]
    assert torch.allclose(y.norm(dim=-1), torch.ones(y.shape[:-1]), atol=1e-5)  # still unit bone vectors
    # Turning about the vertical and mirroring keep each bone's vertical part (up to the swap of sides).
    perm = aug.bone_perm
    assert sorted(perm.tolist()) == list(range(sk.num_bones)) and torch.equal(perm[perm], torch.arange(sk.num_bones))
    children = list(sk.bone_children)
    left_thigh, right_thigh = children.index(17), children.index(8)  # bones ending at the knees
    assert perm[left_thigh] == right_thigh
    for i in range(6):
        kept = any(torch.allclose(y[i, :, :, 1], x[i, s:s + 25, :, 1], atol=1e-6) for s in range(6))
        swapped = any(torch.allclose(y[i, :, :, 1], x[i, s:s + 25][:, perm, 1], atol=1e-6) for s in range(6))
        assert kept or swapped, i
    # Different calls draw different augmentations; the same generator seed the same.
    assert torch.equal(y, aug(x, torch.Generator().manual_seed(0)))
    assert not torch.allclose(y, aug(x, torch.Generator().manual_seed(1))[:, :25])
    with pytest.raises(ValueError, match="cannot lose"):
        MotionAugment(sk, shift=30)(x)


def test_augment_passes_the_gradient_and_r1_measures_the_input_gradient() -> None:
    sk = Skeleton.canonical()
    x = _unit_windows().requires_grad_(True)
    MotionAugment(sk, shift=2)(x).pow(2).sum().backward()
    assert x.grad is not None and x.grad.abs().sum() > 0
    real = _unit_windows().requires_grad_(True)
    w = torch.randn(3)
    logit = (real * w).sum(dim=(1, 2, 3))  # a linear D: |∇|² = Σ w² over the window's values
    expected = (w.pow(2).sum() * real.shape[1] * real.shape[2]).item()
    assert abs(r1_penalty(logit, real).item() - expected) < 1e-3 * expected


def test_rps_trains_with_augmented_discriminator_and_r1(tmp_path: Path) -> None:
    root = write_synthetic_dataset(tmp_path / "data", {"train": 32, "val": 8, "test": 4})
    cfg = tiny()
    cfg.loss.disc_augment = True
    cfg.loss.disc_augment_shift = 4
    cfg.loss.disc_r1_weight = 1.0
    cfg.loss.disc_every = 1
    path = loop.train_stage("rps", cfg, load_dataset(root), "aug", tmp_path / "runs", max_steps=6, progress_bar=False)
    rows = (tmp_path / "runs" / "aug" / "rps" / "train_losses.csv").read_text().splitlines()
    header = rows[0].split(",")
    assert "r1" in header and len(rows) == 7
    r1 = [float(r.split(",")[header.index("r1")]) for r in rows[1:]]
    assert all(v == v and v > 0 for v in r1), r1  # computed on every D step, finite and positive
    state = loop.load_checkpoint(path)
    assert state["config"].loss.disc_augment and all(torch.isfinite(v).all() for v in state["models"]["disc"].values())
