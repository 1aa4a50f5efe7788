"""RPS's training stage: the repletion generator and its window discriminator."""
from __future__ import annotations

import torch
from torch import nn

from danceanyway.eval import foot_shape as FS
from danceanyway.nets import BeatPoseSynthesis, Discriminator, RepletionGenerator

from . import losses as L
from . import motion_losses as M
from .augment import MotionAugment, r1_penalty
from .configs import TrainConfig
from .data import Dataset, Windows, beat_mask, sparse_poses
from .stage_base import Stage, _adam, _update, set_audio_stats


class RpsStage(Stage):
    name = "rps"

    def __init__(self, cfg: TrainConfig, data: Dataset) -> None:
        super().__init__(cfg, data)
        self.gen = RepletionGenerator(data.skeleton, cfg.rps)
        self.disc = Discriminator(data.skeleton, cfg.disc)
        set_audio_stats(self.gen, data)
        self.models = {"rps": self.gen, "disc": self.disc}
        self.optimizers = {"rps": _adam(self.gen, self.optim_cfg), "disc": _adam(self.disc, self.optim_cfg)}
        self.last_d_loss = float("nan")  # logged on the steps without a discriminator update
        self.last_r1 = float("nan")
        lc = cfg.loss
        self.augment = MotionAugment(data.skeleton, int(getattr(lc, "disc_augment_shift", 8))) \
            if getattr(lc, "disc_augment", False) else None
        self.r1_weight = float(getattr(lc, "disc_r1_weight", 0.0))
        self.bps_net: nn.Module | None = None  # loss.rps_bps_keys: attach_bps
        self.kin_skeleton = data.skeleton
        self.bps_noise_dim = cfg.bps.noise_dim
        self.feet, self.foot_cosines = [], (0.0, 0.0, 0.0)
        if self._weight("foot_shape_weight"):
            # The capture's foot ranges from the train windows (eval/foot_shape.py, as the export's).
            sk = data.skeleton
            self.feet = FS.foot_bones(sk.names, sk.bone_children, sk.bone_lengths)
            shape = FS.measure([data.train.poses.reshape(-1, sk.num_bones, 3).numpy()], self.feet)
            self.foot_cosines = M.foot_cosines(shape)

    def attach_bps(self, checkpoint: dict) -> None:
        """The trained BPS whose key poses loss.rps_bps_keys trains with (not trained, not saved)."""
        if checkpoint.get("stage") != "bps":
            raise ValueError(f"loss.rps_bps_keys needs a BPS checkpoint, got a {checkpoint.get('stage')!r} one")
        net = BeatPoseSynthesis(self.kin_skeleton, checkpoint["config"].bps)
        net.load_state_dict(checkpoint["models"]["bps"])
        net.eval().requires_grad_(False)
        self.bps_net = net
        self.bps_noise_dim = checkpoint["config"].bps.noise_dim

    def _inputs(self, w: Windows, train: bool) -> tuple[torch.Tensor, torch.Tensor]:
        """RPS's X and mask: the seed and the data's key poses; while training with
        loss.rps_bps_keys, BPS's key poses instead in that fraction of the windows."""
        seed = self.cfg.bps.seed_frames
        x, m = sparse_poses(w, seed, with_beats=self.cfg.ablation.use_bps)
        if train and self.cfg.ablation.use_bps:
            x, m = self._thinned(w, x, m)
        share = float(getattr(self.cfg.loss, "rps_bps_keys", 0.0))
        if not (train and share > 0 and self.cfg.ablation.use_bps):
            return x, m
        if self.bps_net is None:
            raise ValueError("loss.rps_bps_keys needs a trained BPS: train the bps stage first (attach_bps)")
        net = self.bps_net.to(x.device)
        mask = beat_mask(w)
        seed_mask = mask * (w.beat_frames < seed).float()
        with torch.no_grad():
            noise = torch.randn(len(w), w.beat_frames.shape[1], self.bps_noise_dim, device=x.device)
            keys = net(w.audio, w.beat_frames, mask, w.poses[:, :seed], seed_mask, noise)
            keys = keys / keys.norm(dim=-1, keepdim=True).clamp_min(1e-8)
        chosen = (torch.rand(len(w), device=x.device) < share)[:, None] & (mask > 0) & (w.beat_frames >= seed)
        rows = torch.arange(len(w), device=x.device)[:, None].expand_as(w.beat_frames)
        x = x.clone()
        x[rows[chosen], w.beat_frames[chosen]] = keys[chosen]
        return x * m[..., None, None], m  # none where rps_key_thin left a key out

    def _thinned(self, w: Windows, x: torch.Tensor, m: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """loss.rps_key_thin: in that share of the windows, of the key poses after the seed only
        those whose rank among them is ≡ a random phase (mod rps_key_stride) are kept."""
        share = float(getattr(self.cfg.loss, "rps_key_thin", 0.0))
        stride = int(getattr(self.cfg.loss, "rps_key_stride", 1))
        if stride < 1:
            raise ValueError(f"loss.rps_key_stride {stride}: should be at least 1")
        if share <= 0 or stride == 1:
            return x, m
        seed = self.cfg.bps.seed_frames
        keyed = (beat_mask(w) > 0) & (w.beat_frames >= seed)  # (B, K), beats are sorted
        rank = keyed.long().cumsum(dim=1) - 1
        phase = torch.randint(0, stride, (len(w), 1), device=x.device)
        chosen = (torch.rand(len(w), 1, device=x.device) < share)
        dropped = keyed & chosen & (rank % stride != phase)
        rows = torch.arange(len(w), device=x.device)[:, None].expand_as(w.beat_frames)
        m = m.clone()
        m[rows[dropped], w.beat_frames[dropped]] = 0.0
        return x * m[..., None, None], m

    def _generate(self, w: Windows, inputs: tuple[torch.Tensor, torch.Tensor] | None = None) -> tuple[torch.Tensor, torch.Tensor]:
        x, m = inputs if inputs is not None else self._inputs(w, train=False)
        noise = torch.randn(len(w), x.shape[1], self.cfg.rps.noise_dim, device=x.device)
        return self.run["rps"](w.audio, x, m, noise)

    def _rec(self, pred: torch.Tensor, w: Windows) -> torch.Tensor:
        every = torch.ones(pred.shape[:2], device=pred.device)
        return L.reconstruction_loss(pred, w.poses, every, self.legs, self.cfg.loss.leg_weight)

    def _draws(self) -> int:
        draws = getattr(self.cfg.loss, "rps_draws", 1)  # older pickled configs: one draw
        if draws < 1:
            raise ValueError(f"loss.rps_draws {draws}: should be at least 1")
        return draws

    def _generator_terms(self, pred: torch.Tensor, w: Windows, per_sample: bool) -> dict[str, torch.Tensor]:
        """The weighted per-frame terms: reconstruction and, where switched on, the FK
        position and moment terms; each a scalar or (B,) per window."""
        lc = self.cfg.loss
        every = torch.ones(pred.shape[:2], device=pred.device)
        terms = {"rec": L.reconstruction_loss(pred, w.poses, every, self.legs, lc.leg_weight, per_sample)}
        if self._weight("fk_weight"):
            terms["fk"] = M.fk_position_loss(pred, w.poses, every, self.kin, per_sample)
        if self._weight("moment_weight"):
            terms["moment"] = M.moment_loss(pred, w.poses, self.kin, int(getattr(lc, "moment_segment", 0)), per_sample)
        if self._weight("speed_profile_weight"):
            terms["profile"] = M.moment_loss(pred, w.poses, self.kin, int(getattr(lc, "speed_profile_segment", 2)), per_sample)
        if self._weight("foot_shape_weight"):
            terms["foot"] = M.foot_shape_loss(pred, self.feet, self.foot_cosines, per_sample)
        return terms

    def _weighted(self, terms: dict[str, torch.Tensor]) -> torch.Tensor:
        weights = {"rec": self.cfg.loss.rec_weight, "fk": self._weight("fk_weight"),
                   "moment": self._weight("moment_weight"), "profile": self._weight("speed_profile_weight"),
                   "foot": self._weight("foot_shape_weight")}
        total = weights["rec"] * terms["rec"]
        for name in ("fk", "moment", "profile", "foot"):
            if name in terms:
                total = total + weights[name] * terms[name]
        return total

    def train_step(self, w: Windows, step: int) -> dict[str, float]:
        lc, ab = self.cfg.loss, self.cfg.ablation
        adversarial = self.epoch < self.optim_cfg.epochs - getattr(lc, "adv_off_epochs", 0)
        draws = self._draws()
        # draws > 1: every window under several noise draws, trained through the closest
        # (losses.best_of_draws), so that RPS's noise picks one committed motion instead of
        # the average of the motions that fit the key poses.
        drawn = w.repeat(draws) if draws > 1 else w
        # One set of key poses per window, the same under each of its draws.
        x, m = self._inputs(w, train=True)
        if draws > 1:
            x, m = x.repeat((draws,) + (1,) * (x.dim() - 1)), m.repeat(draws, 1)
        pred, z = self._generate(drawn, (x, m))
        terms = self._generator_terms(pred, drawn, per_sample=draws > 1)
        if draws > 1:
            per_draw = self._weighted(terms).reshape(draws, len(w))
            total = L.best_of_draws(per_draw, getattr(lc, "rps_draw_relax", 0.05))
            terms = {k: v.reshape(draws, len(w)).min(dim=0).values.mean() for k, v in terms.items()}
        else:
            total = self._weighted(terms)
        if self._weight("rps_diversity_weight"):
            if draws < 2:
                raise ValueError("loss.rps_diversity_weight needs loss.rps_draws ≥ 2 (it spreads the draws apart)")
            margin = float(getattr(lc, "rps_diversity_margin", 0.05))
            pair = pred.reshape(draws, len(w), *pred.shape[1:])
            spread = (pair[0] - pair[1]).abs().mean(dim=(1, 2, 3))  # (B,) per window
            diversity = (torch.relu(margin - spread) / margin).mean()
            total = total + self._weight("rps_diversity_weight") * diversity
            terms["diversity"] = diversity
        out = {"rec": terms.pop("rec").item(), "adv": float("nan")}  # the CSV's column order
        out.update({name: value.item() for name, value in terms.items()})
        if adversarial:
            adv = L.generator_adv_loss(self.run["disc"](self._for_disc(pred)))
            total = total + lc.adv_weight * adv
            out["adv"] = adv.item()
        if ab.use_rtc:
            rtc, _, _ = L.rtc_loss(z, drawn.poses, lc.rtc_segment, lc.rtc_stride, None, ab.randomized_rtc)
            total = total + lc.rtc_weight * rtc
            out["rtc"] = rtc.item()
        _update(total, self.gen, self.optimizers["rps"], self.optim_cfg.grad_clip)
        out["g_total"] = total.item()
        if adversarial and step % lc.disc_every == 0:
            # Real and fake in one forward pass: one DDP forward per backward.
            real = self._for_disc(w.poses).requires_grad_(self.r1_weight > 0)
            fake = self._for_disc(pred[:len(w)].detach())  # one draw per window
            if self.r1_weight > 0:
                with torch.backends.cudnn.flags(enabled=False):  # cuDNN's GRU has no double backward
                    logits = self.run["disc"](torch.cat([real, fake]))
            else:
                logits = self.run["disc"](torch.cat([real, fake]))
            d_loss = L.discriminator_loss(logits[:len(w)], logits[len(w):])
            if self.r1_weight > 0:
                r1 = r1_penalty(logits[:len(w)], real)
                d_loss = d_loss + 0.5 * self.r1_weight * r1
                self.last_r1 = r1.item()
            _update(d_loss, self.disc, self.optimizers["disc"], self.optim_cfg.grad_clip)
            self.last_d_loss = d_loss.item()
        out["d"] = self.last_d_loss
        if self.r1_weight > 0:
            out["r1"] = self.last_r1
        return out

    def _for_disc(self, poses: torch.Tensor) -> torch.Tensor:
        """What the discriminator sees of a batch: augmented (loss.disc_augment) or as it is."""
        return self.augment(poses) if self.augment is not None else poses

    def val_losses(self, w: Windows) -> dict[str, float]:
        pred, _ = self._generate(w)
        out = {"rec": self._rec(pred, w).item()}
        if self.kin is not None:  # logged whatever the weights: how far the motion's energy is off
            out["moment"] = M.moment_loss(pred, w.poses, self.kin).item()
        return out
