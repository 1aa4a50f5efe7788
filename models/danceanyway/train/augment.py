"""Random augmentation of the windows the discriminator judges (DiffAugment for motion).

A discriminator trained on 28 songs learns them by heart and then says little the
generator can use (Zhao et al. 2020, "Differentiable Augmentation for Data-Efficient GAN
Training": 100-shot image GANs work once real *and* fake images are augmented, in the
discriminator's step and in the generator's). Here each window is, independently:
mirrored (left and right bones swapped, x negated) with probability ½, turned about the
vertical by a uniform angle, and cut to `T − shift` frames from a random start (one start
per call), so the judgement cannot rest on a facing, a side or a window position. Every
step is a linear map of the unit bone vectors, so the generator's gradient passes through.
"""
from __future__ import annotations

import math

import torch

from danceanyway.nets import Skeleton


class MotionAugment:
    def __init__(self, skeleton: Skeleton, shift: int, mirror_axis: int = 0) -> None:
        if shift < 0:
            raise ValueError(f"loss.disc_augment_shift {shift}: should be ≥ 0 frames")
        joints = skeleton.mirror_permutation()
        children = list(skeleton.bone_children)
        # Bone b ends at joint children[b]; its mirror ends at the mirrored joint.
        self.bone_perm = torch.as_tensor([children.index(joints[c]) for c in children], dtype=torch.int64)
        sign = torch.ones(3)
        sign[mirror_axis] = -1.0
        self.sign = sign
        self.shift = shift

    def __call__(self, poses: torch.Tensor, generator: torch.Generator | None = None) -> torch.Tensor:
        """(B, T, bones, 3) unit bone vectors → (B, T − shift, bones, 3), each window augmented."""
        b, t = poses.shape[:2]
        if t <= self.shift:
            raise ValueError(f"disc augmentation: windows of {t} frames cannot lose {self.shift}")
        dev = poses.device
        flip = (torch.rand(b, generator=generator) < 0.5).to(dev)
        mirrored = poses[:, :, self.bone_perm.to(dev)] * self.sign.to(dev, poses.dtype)
        x = torch.where(flip[:, None, None, None], mirrored, poses)
        angle = (torch.rand(b, generator=generator) * 2 * math.pi).to(dev, poses.dtype)
        c, s = torch.cos(angle)[:, None, None], torch.sin(angle)[:, None, None]
        px, py, pz = x.unbind(-1)
        x = torch.stack((c * px + s * pz, py, -s * px + c * pz), dim=-1)
        start = int(torch.randint(0, self.shift + 1, (1,), generator=generator))
        return x[:, start:start + t - self.shift]


def r1_penalty(real_logit: torch.Tensor, real_input: torch.Tensor) -> torch.Tensor:
    """Mescheder et al. 2018's R1: mean over windows of |∇ₓ D(x)|² at the real windows
    (real_input must require grad and have produced real_logit); weighted γ/2 by the caller."""
    (grad,) = torch.autograd.grad(real_logit.sum(), real_input, create_graph=True)
    return grad.pow(2).reshape(grad.shape[0], -1).sum(dim=1).mean()
