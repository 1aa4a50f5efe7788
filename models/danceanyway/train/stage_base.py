"""The training stages' common base (`Stage`) and helpers: Adam, one update, audio statistics."""
from __future__ import annotations

from abc import ABC, abstractmethod

import torch
from torch import nn

from danceanyway.nets.layers import FeatureNorm

from . import motion_losses as M
from .configs import OptimConfig, TrainConfig
from .data import Dataset, Windows


def _adam(module: nn.Module, cfg: OptimConfig) -> torch.optim.Adam:
    return torch.optim.Adam(module.parameters(), lr=cfg.lr, betas=cfg.betas)


def set_audio_stats(module: nn.Module, data: Dataset) -> None:
    for sub in module.modules():
        if isinstance(sub, FeatureNorm):
            sub.set_stats(torch.from_numpy(data.audio_mean), torch.from_numpy(data.audio_std))


def _update(loss: torch.Tensor, module: nn.Module, optim: torch.optim.Optimizer, clip: float) -> None:
    optim.zero_grad(set_to_none=True)
    loss.backward()
    if clip > 0:
        nn.utils.clip_grad_norm_(module.parameters(), clip)
    optim.step()


class Stage(ABC):
    name: str
    models: dict[str, nn.Module]
    optimizers: dict[str, torch.optim.Optimizer]

    def __init__(self, cfg: TrainConfig, data: Dataset) -> None:
        self.cfg = cfg
        self.optim_cfg = cfg.optim(self.name)
        self.legs = data.skeleton.leg_bones()
        self.kin = M.Kinematics(data.skeleton) if data.skeleton.bone_lengths else None
        self.run: dict[str, nn.Module] = {}
        self.epoch = 0  # set by the loop before each epoch

    def _weight(self, name: str) -> float:
        """A LossConfig weight (0 in configs pickled before it existed); position terms need bone lengths."""
        weight = float(getattr(self.cfg.loss, name, 0.0))
        if weight and self.kin is None:
            raise ValueError(f"loss.{name} = {weight} needs the skeleton's bone lengths (skeleton.json boneLengths)")
        return weight

    @abstractmethod
    def train_step(self, w: Windows, step: int) -> dict[str, float]:
        """One optimization step on a batch; returns the losses to log."""

    @abstractmethod
    def val_losses(self, w: Windows) -> dict[str, float]:
        """Losses on a validation batch (called under no_grad, in eval mode)."""
