"""The trajectory predictor's training stages (ours, and the paper's autoregressive decoder)."""
from __future__ import annotations

import dataclasses
import torch

from danceanyway.nets import TrajectoryPredictor

from . import losses as L
from . import motion_losses as M
from .configs import TrainConfig
from .data import Dataset, Windows
from .stage_base import Stage, _adam, _update


class TrajStage(Stage):
    name = "traj"
    autoregressive = False

    def __init__(self, cfg: TrainConfig, data: Dataset) -> None:
        super().__init__(cfg, data)
        # The paper's autoregressive decoder is compared as published: in world coordinates.
        canonical = getattr(cfg.traj, "canonical_heading", False) and not self.autoregressive
        self.net = TrajectoryPredictor(data.skeleton, dataclasses.replace(
            cfg.traj, autoregressive=self.autoregressive, canonical_heading=canonical))
        self.net.set_stats(torch.from_numpy(data.disp_std))
        self.models = {self.name: self.net}
        self.optimizers = {self.name: _adam(self.net, self.optim_cfg)}

    def _loss(self, w: Windows, teacher_forced: bool) -> torch.Tensor:
        teacher = w.root_disp if teacher_forced and self.autoregressive else None
        pred_m = self.run[self.name](w.poses, teacher)  # (B, T, 3) metres/frame
        loss = L.trajectory_loss(pred_m / self.net.disp_std, w.root_disp / self.net.disp_std)
        if self._weight("traj_contact_weight"):
            loss = loss + self._weight("traj_contact_weight") * M.contact_slide_loss(
                pred_m, w.poses, w.root_disp, self.kin, self.net.disp_std)
        if self._weight("traj_speed_weight"):
            loss = loss + self._weight("traj_speed_weight") * M.root_speed_loss(pred_m, w.root_disp, self.net.disp_std)
        return loss

    def train_step(self, w: Windows, step: int) -> dict[str, float]:
        loss = self._loss(w, teacher_forced=True)
        _update(loss, self.net, self.optimizers[self.name], self.optim_cfg.grad_clip)
        return {"loss": loss.item()}

    def val_losses(self, w: Windows) -> dict[str, float]:
        return {"loss": self._loss(w, teacher_forced=False).item()}  # free-running, as at inference


class TrajArStage(TrajStage):
    """The paper's autoregressive trajectory decoder, trained only to compare with ours."""

    name = "traj_ar"
    autoregressive = True
