"""BPS's training stage: the beat poses, through the best of several noise draws, and its beat-pose discriminator."""
from __future__ import annotations

import torch

from danceanyway.nets.layers import hip_heading, turn_about_up
from danceanyway.nets import BeatDiscriminator, BeatPoseSynthesis

from . import losses as L
from . import motion_losses as M
from .augment import r1_penalty
from .configs import TrainConfig
from .data import Dataset, Windows, beat_mask, beat_targets
from .stage_base import Stage, _adam, _update, set_audio_stats


class BpsStage(Stage):
    name = "bps"

    def __init__(self, cfg: TrainConfig, data: Dataset) -> None:
        super().__init__(cfg, data)
        self.net = BeatPoseSynthesis(data.skeleton, cfg.bps)
        set_audio_stats(self.net, data)
        self.models = {"bps": self.net}
        self.optimizers = {"bps": _adam(self.net, self.optim_cfg)}
        self.adv_weight = float(getattr(cfg.loss, "bps_adv_weight", 0.0))
        if self.adv_weight > 0:
            self.disc = BeatDiscriminator(data.skeleton)
            self.models["bps_disc"] = self.disc
            self.optimizers["bps_disc"] = _adam(self.disc, self.optim_cfg)

    def _per_draw(self, w: Windows, draws: int, body_scores: bool = False,
                  out: dict[str, torch.Tensor] | None = None) -> tuple[torch.Tensor, torch.Tensor | None]:
        """Reconstruction loss of each window under `draws` noise draws (draws, B), and with
        body_scores the same loss on facing-removed poses (no gradient), to pick draws by;
        `out` receives the poses (draws·B, K, bones, 3) and their mask."""
        c = self.cfg.bps
        mask = beat_mask(w)  # (B, K)
        seed_mask = mask * (w.beat_frames < c.seed_frames).float()
        noise = torch.randn(draws * len(w), c.max_beats, c.noise_dim, device=mask.device)

        def rep(x: torch.Tensor) -> torch.Tensor:
            return x.repeat((draws,) + (1,) * (x.dim() - 1))

        pred = self.run["bps"](rep(w.audio), rep(w.beat_frames), rep(mask), rep(w.poses[:, :c.seed_frames]),
                               rep(seed_mask), noise)
        target = rep(beat_targets(w))
        if out is not None:
            out["pred"], out["mask"] = pred, rep(mask)
        per = L.reconstruction_loss(pred, target, rep(mask), self.legs, self.cfg.loss.leg_weight, per_sample=True)
        if self._weight("fk_weight"):
            per = per + self._weight("fk_weight") * M.fk_position_loss(pred, target, rep(mask), self.kin, True)
        if self._weight("beat_change_weight"):
            per = per + self._weight("beat_change_weight") * M.beat_change_loss(pred, target, rep(mask), self.kin, True)
        body = None
        if body_scores:
            with torch.no_grad():
                def facing_removed(p: torch.Tensor) -> torch.Tensor:
                    return turn_about_up(p, hip_heading(p, self.net.hips).unsqueeze(-2))
                body = L.reconstruction_loss(facing_removed(pred), facing_removed(target), rep(mask), self.legs,
                                             self.cfg.loss.leg_weight, per_sample=True).reshape(draws, len(w))
        return per.reshape(draws, len(w)), body

    def _loss(self, w: Windows, out: dict[str, torch.Tensor] | None = None) -> torch.Tensor:
        c = self.cfg.bps
        mask = beat_mask(w)  # (B, K)
        seed_mask = mask * (w.beat_frames < c.seed_frames).float()
        noise = torch.randn(len(w), c.max_beats, c.noise_dim, device=mask.device)
        pred = self.run["bps"](w.audio, w.beat_frames, mask, w.poses[:, :c.seed_frames], seed_mask, noise)
        if out is not None:
            out["pred"], out["mask"] = pred, mask
        target = beat_targets(w)
        loss = L.reconstruction_loss(pred, target, mask, self.legs, self.cfg.loss.leg_weight)
        if self._weight("fk_weight"):
            loss = loss + self._weight("fk_weight") * M.fk_position_loss(pred, target, mask, self.kin)
        if self._weight("beat_change_weight"):
            loss = loss + self._weight("beat_change_weight") * M.beat_change_loss(pred, target, mask, self.kin)
        return loss

    def _draws(self) -> int:
        draws = getattr(self.cfg.loss, "bps_draws", 1)  # older pickled configs: one draw
        if draws < 1:
            raise ValueError(f"loss.bps_draws {draws}: should be at least 1")
        return draws

    def train_step(self, w: Windows, step: int) -> dict[str, float]:
        made: dict[str, torch.Tensor] = {}
        if self._draws() > 1:
            select = getattr(self.cfg.loss, "bps_draw_select", "world")
            if select not in ("world", "body"):
                raise ValueError(f"loss.bps_draw_select {select!r}: should be world or body")
            per, body = self._per_draw(w, self._draws(), body_scores=select == "body", out=made)
            loss = L.best_of_draws(per, self.cfg.loss.bps_draw_relax, body)
        else:
            loss = self._loss(w, out=made)
        logged = {"loss": loss.item()}
        if self.adv_weight > 0:
            # Every draw's poses are judged: each should look like a dancer's, not only the best.
            adv = L.generator_adv_loss(self.run["bps_disc"](made["pred"], made["mask"]))
            loss = loss + self.adv_weight * adv
            logged["adv"] = adv.item()
        _update(loss, self.net, self.optimizers["bps"], self.optim_cfg.grad_clip)
        if self.adv_weight > 0:
            logged["d"] = self._disc_step(w, made["pred"][:len(w)].detach())
        return logged

    def _disc_step(self, w: Windows, fake: torch.Tensor) -> float:
        """One step of the beat-pose discriminator: the data's beat poses against BPS's, R1 on the data's."""
        mask = beat_mask(w)
        real = beat_targets(w).requires_grad_(True)
        logits = self.run["bps_disc"](torch.cat([real, fake]), torch.cat([mask, mask]))
        d_loss = L.discriminator_loss(logits[:len(w)], logits[len(w):])
        gamma = float(getattr(self.cfg.loss, "bps_disc_r1_weight", 1.0))
        if gamma > 0:
            d_loss = d_loss + 0.5 * gamma * r1_penalty(logits[:len(w)], real)
        _update(d_loss, self.disc, self.optimizers["bps_disc"], self.optim_cfg.grad_clip)
        return d_loss.item()

    def val_losses(self, w: Windows) -> dict[str, float]:
        out = {"loss": self._loss(w).item()}  # one draw: the same figure whatever the config
        if self._draws() > 1:
            out["best_of_draws"] = self._per_draw(w, self._draws())[0].min(dim=0).values.mean().item()
        return out
