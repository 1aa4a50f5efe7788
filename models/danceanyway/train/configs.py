"""Training configurations: one dataclass per concern, composed into presets.

- paper: the paper's optimizer settings and epochs, wider networks; for a GPU.
- cpu:   narrower networks and fewer epochs, sized from measured step times to train
         all three networks in about 2.5 hours on a 2-core machine (MODEL_CARD.md).
- cpu-moving: the cpu networks with issue 16's position terms, for the levelled,
         tempo-augmented build (an experiment, not shipped: see its docstring).
- cpu-lively: cpu-moving with the moment term per 1 s stretch and stronger,
         and BPS's beat-to-beat change matched to the data's (shipped until 2026-12-18).
- cpu-lively-dar: cpu-lively with RPS's mode-seeking and speed-profile terms and an
         augmented discriminator with R1 at 5× the weight (the shipped RPS until 2026-12-18, night)
         (MODEL_CARD.md "A discriminator that helps").
- cpu-lively-dbk: cpu-lively-dar with RPS given BPS's key poses in a quarter of its
         training windows (not shipped; MODEL_CARD.md "RPS trained on BPS's key poses").
- cpu-lively-bdadv: cpu-lively-dar with BPS through 16 draws against a beat-pose
         discriminator: the set shipped on 2026-12-18 (MODEL_CARD.md, run `cpu-lively-badv01d16`).
- cpu-lively-bd32: cpu-lively-bdadv through 32 draws (run `cpu-lively-badv01d32`): the shipped
         networks (with the engine's tempo warp, spec.json tempoWarp).
- cpu-lively-m05: cpu-lively-bd32 with RPS's moment term at 0.5 (RPS run `cpu-lively-bd32-m05`;
         better on val, worse on test: not shipped, MODEL_CARD.md "Choosing on val").
- tiny:  a few-thousand-parameter version for CI tests (seconds).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from danceanyway.nets import (
    AudioEncoderConfig, BpsConfig, DiscriminatorConfig, PoseEncoderConfig, RpsConfig, TrajConfig, TransformerConfig,
)

STAGES = ("bps", "rps", "traj")  # exported
TRAINABLE_STAGES = STAGES + ("traj_ar",)  # traj_ar: the paper's autoregressive decoder, to compare


@dataclass
class OptimConfig:
    lr: float = 1e-4
    betas: tuple[float, float] = (0.5, 0.99)
    batch_size: int = 8
    epochs: int = 500
    grad_clip: float = 1.0


@dataclass
class LossConfig:
    leg_weight: float = 0.3
    rec_weight: float = 1.0  # λ_rec; with λ_adv keeps the authors' 100 : 1 ratio (500 : 5)
    adv_weight: float = 0.01  # λ_adv
    rtc_weight: float = 0.05  # λ_RTC, not published
    rtc_segment: int = 25  # m
    rtc_stride: int = 5  # d
    disc_every: int = 2  # one discriminator step per this many generator steps
    # The discriminator's data (train/augment.py): real and fake windows each mirrored,
    # turned and cut by `disc_augment_shift` frames at random, in D's step and in G's
    # adversarial term (DiffAugment); and R1 (γ/2 · |∇ D(real)|², Mescheder 2018). Off = the paper's.
    disc_augment: bool = False
    disc_augment_shift: int = 8
    disc_r1_weight: float = 0.0  # γ
    # The last this-many RPS epochs train without the adversarial term (and no D steps).
    # After ~12 epochs against D our generator starts moving in bursts locked to window
    # positions (D's bidirectional GRU can locate them), while its val reconstruction
    # rises; a reconstruction-only epoch at the end removes the bursts and keeps what the
    # adversarial epochs taught (MODEL_CARD.md "Discriminator").
    adv_off_epochs: int = 0
    # BPS: noise draws per window and step; > 1 trains through the best draw of each
    # window (losses.best_of_draws) so that the noise spreads the beat poses like the data.
    bps_draws: int = 1
    bps_draw_relax: float = 0.05
    # "world": the draw closest in the loss itself wins; "body": the closest once every
    # beat pose (and its target) is turned to face +x, so that the body's configuration,
    # not its facing, decides which draw trains.
    bps_draw_select: str = "world"
    # RPS: noise draws per window and step, the same relaxed best-of-draws as BPS's over the
    # per-window generator loss (reconstruction + position terms); 1 = the paper's one draw.
    rps_draws: int = 1
    rps_draw_relax: float = 0.05
    # RPS: with rps_draws ≥ 2, how far the first two draws of a window must lie apart (mean
    # |difference| of the unit bone vectors; hinge relu(margin − d) / margin). The shipped RPS
    # ignores its noise (two draws differ by 0.0002 on average): a mode-seeking term.
    rps_diversity_weight: float = 0.0
    rps_diversity_margin: float = 0.05
    # RPS: this fraction of the training windows get their key poses from a trained BPS (one
    # noise draw, no gradient; the bps stage of run `rps_bps_keys_run`, "" = this run's), the
    # rest the data's; the target stays the data's motion. RPS trained only on the data's keys
    # interpolates them, and at inference BPS's keys are tamer than the data's: here it must
    # find the data's motion from keys like the ones it will be given. 0 = the paper's.
    rps_bps_keys: float = 0.0
    rps_bps_keys_run: str = ""
    # RPS: in this share of the training windows only every `rps_key_stride`-th key pose after
    # the seed is given (a random phase per window); the rest are left out of X and the mask,
    # the target stays the data's motion. With every beat a key RPS stays close to their
    # interpolation, and −BPS (no keys) moves like the dancers: fewer keys ask RPS for the
    # motion between them. The engine gives the same stride (spec.json keyStride, export
    # --key-stride). 0 / stride 1 = the paper's.
    rps_key_thin: float = 0.0
    rps_key_stride: int = 1
    # Issue 16's position terms (train/motion_losses.py); 0 = the paper's configuration.
    fk_weight: float = 0.0  # BPS and RPS: L1 on forward-kinematics joint positions
    beat_change_weight: float = 0.0  # BPS: each joint's mean beat-to-beat change vs the target's
    # BPS: an adversarial term from a beat-pose discriminator (nets/bps.py BeatDiscriminator:
    # each beat's pose and change from the previous beat, facing removed), on every draw's
    # poses, with R1 (γ) on the real ones; 0 = the paper's (BPS has no discriminator).
    bps_adv_weight: float = 0.0
    bps_disc_r1_weight: float = 1.0
    moment_weight: float = 0.0  # RPS: per-joint RMS speed and mean |acceleration| vs the target's
    moment_segment: int = 0  # frames per stretch the moments are matched over; 0 = the whole window
    # RPS: the moments again per `speed_profile_segment` frames, beside the per-stretch term
    # above: when the frames are fast or slow (the beats' slow frames), not only how fast.
    speed_profile_weight: float = 0.0
    speed_profile_segment: int = 2
    foot_shape_weight: float = 0.0  # RPS: each foot inside the train windows' ankle-heel-toe and shin-sole ranges
    traj_contact_weight: float = 0.0  # trajectory: the stance foot does not slide at GT contacts
    traj_speed_weight: float = 0.0  # trajectory: mean horizontal root speed vs the target's


@dataclass
class AblationConfig:
    use_bps: bool = True  # False: '− BPS', X holds only the seed poses
    use_rtc: bool = True  # False: '− RTC'
    randomized_rtc: bool = True  # False: '− rand.', n fixed to 0

    @staticmethod
    def from_name(name: str) -> "AblationConfig":
        choices = {"none": AblationConfig(), "no-bps": AblationConfig(use_bps=False),
                   "no-rtc": AblationConfig(use_rtc=False), "no-rand": AblationConfig(randomized_rtc=False)}
        if name not in choices:
            raise ValueError(f"unknown ablation {name!r}; should be one of {', '.join(choices)}")
        return choices[name]


@dataclass
class SamplingConfig:
    # How often each training window is drawn: ∝ (windows of its genre)^−genre_balance.
    # 0 = every window equally often (the paper's); 1 = every genre equally often. Our build
    # is 62 % waltz (10 220 of 16 452 windows; cha-cha 9 %), so the networks learn the
    # waltz's pace. Epochs keep their length; draws are with replacement, seeded per epoch.
    genre_balance: float = 0.0


@dataclass
class RunConfig:
    seed: int = 0
    save_every_minutes: float = 10.0
    log_every_steps: int = 10
    threads: int = 1


@dataclass
class TrainConfig:
    name: str
    bps: BpsConfig
    rps: RpsConfig
    disc: DiscriminatorConfig
    traj: TrajConfig
    bps_optim: OptimConfig
    rps_optim: OptimConfig
    traj_optim: OptimConfig
    loss: LossConfig = field(default_factory=LossConfig)
    ablation: AblationConfig = field(default_factory=AblationConfig)
    sampling: SamplingConfig = field(default_factory=SamplingConfig)
    run: RunConfig = field(default_factory=RunConfig)

    def optim(self, stage: str) -> OptimConfig:
        return {"bps": self.bps_optim, "rps": self.rps_optim, "traj": self.traj_optim, "traj_ar": self.traj_optim}[stage]

    def replace(self, **changes: object) -> "TrainConfig":
        return dataclasses.replace(self, **changes)


def paper() -> TrainConfig:
    """The paper's heads, blocks, optimizer, batch and epochs. Widths are not published;
    BPS takes the authors' code's 84, RPS and traj the widest that keep the three ONNX
    files within the app's 15 MB together (≈ 14.3 MB)."""
    pose = PoseEncoderConfig(joint_channels=(64, 64), part_channels=64, out_dim=16)
    return TrainConfig(
        name="paper",
        bps=BpsConfig(audio=AudioEncoderConfig(chroma_dim=4, hidden=64), pose=pose,
                      transformer=TransformerConfig(width=84, heads=4, blocks=6, mlp_ratio=4)),
        rps=RpsConfig(audio=AudioEncoderConfig(chroma_dim=6, hidden=64), pose=pose,
                      encoder=TransformerConfig(width=96, heads=8, blocks=6, mlp_ratio=2),
                      latent=TransformerConfig(width=96, heads=3, blocks=8, mlp_ratio=2),
                      motion=TransformerConfig(width=96, heads=3, blocks=4, mlp_ratio=2)),
        disc=DiscriminatorConfig(pose=pose, gru_hidden=64, frame_hidden=16, readout="mean"),
        traj=TrajConfig(pose=pose, encoder=TransformerConfig(width=64, heads=4, blocks=6, mlp_ratio=4),
                        decoder=TransformerConfig(width=64, heads=1, blocks=8, mlp_ratio=4)),
        bps_optim=OptimConfig(lr=1e-4, betas=(0.5, 0.99), batch_size=8, epochs=500),
        rps_optim=OptimConfig(lr=1e-4, betas=(0.5, 0.99), batch_size=8, epochs=250),
        traj_optim=OptimConfig(lr=1e-5, betas=(0.8, 0.99), batch_size=8, epochs=700),
    )


def cpu() -> TrainConfig:
    """Widths 64/72/64 (≈ 8 MB of ONNX together); epochs from measured step times.

    The pose encoder is the costliest part per frame on a CPU, so its joint level is
    16 channels with a 3-frame temporal kernel (the paper config: 64, kernel 5). BPS
    and RPS predict corrections to the seed pose and to the interpolation of the key
    poses (BpsConfig.residual_seed, RpsConfig.residual_interpolation): from our small
    data the plain networks memorize, or need many more steps to reproduce their inputs.
    """
    pose = PoseEncoderConfig(joint_channels=(16, 16), part_channels=32, out_dim=16, temporal_kernel=3)
    return TrainConfig(
        name="cpu",
        bps=BpsConfig(pose=pose, residual_seed=True,
                      transformer=TransformerConfig(width=64, heads=4, blocks=6, mlp_ratio=2)),
        rps=RpsConfig(pose=pose, residual_interpolation=True,
                      encoder=TransformerConfig(width=72, heads=8, blocks=6, mlp_ratio=2),
                      latent=TransformerConfig(width=72, heads=3, blocks=8, mlp_ratio=2),
                      motion=TransformerConfig(width=72, heads=3, blocks=4, mlp_ratio=2)),
        disc=DiscriminatorConfig(pose=pose, gru_hidden=32, frame_hidden=8, readout="mean"),
        traj=TrajConfig(pose=pose, encoder=TransformerConfig(width=64, heads=4, blocks=6, mlp_ratio=2),
                        decoder=TransformerConfig(width=64, heads=1, blocks=8, mlp_ratio=2)),
        # Larger batches and learning rates than the paper's: fewer, cheaper steps per epoch.
        # BPS trains through the best of 8 noise draws per window: with one draw it ignored
        # its noise and held near the seed pose; chosen over 1/4/16 draws and 2–30 epochs
        # by FID_k on the val songs (MODEL_CARD.md "BPS: the best of several noise draws").
        bps_optim=OptimConfig(lr=5e-4, betas=(0.5, 0.99), batch_size=32, epochs=25),
        rps_optim=OptimConfig(lr=3e-4, betas=(0.5, 0.99), batch_size=16, epochs=21),
        loss=LossConfig(adv_off_epochs=1, bps_draws=8),  # RPS: 20 adversarial epochs, then one without
        traj_optim=OptimConfig(lr=3e-4, betas=(0.8, 0.99), batch_size=32, epochs=30),
    )


def cpu_moving() -> TrainConfig:
    """The CPU networks with issue 16's position terms, sized for the levelled, tempo-augmented
    build (16.5k train windows, 5× the mirror-only build's): 1028 steps per network, so all
    three train within one session on a 2-core machine shared with other work.

    Measured on the val songs (MODEL_CARD.md "Livelier motion: a first run"): the legs move
    about twice as much as the shipped set's and the root travels 40 % faster, at the same
    FID_k, but RPS puts a burst at window frames 35–37 (up to 12× the median phase speed;
    tests/unit/generation/shipped-motion.test.ts bounds it at 2.5×): a per-window moment
    term can be met by a burst at one fixed frame. Not shipped; kept to reproduce and build on.
    """
    base = cpu()
    return base.replace(
        name="cpu-moving",
        bps_optim=dataclasses.replace(base.bps_optim, epochs=2),
        rps_optim=dataclasses.replace(base.rps_optim, epochs=1),
        traj_optim=dataclasses.replace(base.traj_optim, epochs=2),
        loss=LossConfig(adv_off_epochs=0, bps_draws=8, fk_weight=0.1, moment_weight=0.05,
                        traj_contact_weight=0.5, traj_speed_weight=0.5),
    )


def cpu_lively() -> TrainConfig:
    """`cpu-moving` with two changes against dull motion (MODEL_CARD.md "Livelier motion"):
    RPS's moment term matched per 1 s stretch (`moment_segment` 10) and four times stronger
    (0.2), still 1028 steps: the per-window term of cpu-moving was met by a
    burst at fixed window frames, and at 0.05 left the joint speed at 0.58× the data's; and
    BPS's beat-to-beat joint change matched to the data's (`beat_change_weight` 0.1): RPS
    given the true beat poses moves at 0.91× the data's joint speed on val, given BPS's at
    0.59×; and the trajectory's root-speed term at 2.0 (cpu-moving 0.5): from the true poses
    cpu-moving's network predicts 0.51× the data's root speed on val (0.73× its travel)."""
    base = cpu_moving()
    return base.replace(
        name="cpu-lively",
        loss=dataclasses.replace(base.loss, moment_weight=0.2, moment_segment=10, beat_change_weight=0.1,
                                 traj_speed_weight=2.0),
    )


def cpu_lively_dar() -> TrainConfig:
    """`cpu-lively` with RPS trained against a discriminator that helps (MODEL_CARD.md
    "Livelier motion", run `cpu-lively-dar`): through the better of 2 noise draws with the
    mode-seeking hinge (0.2; cpu-lively's RPS ignores its noise), the per-2-frame
    speed profile (0.2) beside the per-second moments, and the discriminator's windows
    augmented (mirror, turn, 8-frame cut; DiffAugment) with R1 (γ 1) and 5× its weight
    (λ_adv 0.05). BPS and the trajectory network are cpu-lively's."""
    base = cpu_lively()
    return base.replace(
        name="cpu-lively-dar",
        loss=dataclasses.replace(base.loss, rps_draws=2, rps_diversity_weight=0.2, speed_profile_weight=0.2,
                                 disc_augment=True, disc_r1_weight=1.0, adv_weight=0.05),
    )


def cpu_lively_dbk() -> TrainConfig:
    """`cpu-lively-dar` with RPS given the trained BPS's key poses in a quarter of its training
    windows (`loss.rps_bps_keys` 0.25; the run's own BPS, trained first; MODEL_CARD.md "RPS
    trained on BPS's key poses", run `cpu-lively-dbk25`): on the val songs the knee-bend range
    0.55× → 0.79× the data's at FID_k 62.9 → 66.9; on test FID_k 97.0, FID_g 32.0 (the
    shipped set's 89.3, 28.5). Not shipped; kept to reproduce and build on."""
    base = cpu_lively_dar()
    return base.replace(name="cpu-lively-dbk", loss=dataclasses.replace(base.loss, rps_bps_keys=0.25))


def cpu_lively_bdadv() -> TrainConfig:
    """`cpu-lively-dar` with BPS through the best of 16 noise draws (was 8) and against the
    beat-pose discriminator (`loss.bps_adv_weight` 0.01; MODEL_CARD.md "BPS against a
    beat-pose discriminator", run `cpu-lively-badv01d16`): with `cpu-lively-dar`'s RPS and
    trajectory, val FID_k 61.6 (mean of three eval seeds; 63.6), FID_g 25.7 (29.7), more
    diverse and faster. RPS and trajectory as `cpu-lively-dar`'s; the shipped set (2026-12-18)."""
    base = cpu_lively_dar()
    return base.replace(name="cpu-lively-bdadv", loss=dataclasses.replace(base.loss, bps_draws=16, bps_adv_weight=0.01))


def cpu_lively_bd32() -> TrainConfig:
    """`cpu-lively-bdadv` with BPS through the best of 32 noise draws (run `cpu-lively-badv01d32`,
    MODEL_CARD.md "Choosing on val"): over ten eval seeds on val, root speed 0.63 -> 0.80x the
    data's, knee-bend range 0.63 -> 0.72x, FID_g 25.1 -> 24.6, FID_k 63.6 -> 69.3. RPS and
    trajectory as `cpu-lively-dar`'s; the shipped set (2026-12-18, evening)."""
    base = cpu_lively_bdadv()
    return base.replace(name="cpu-lively-bd32", loss=dataclasses.replace(base.loss, bps_draws=32))


def cpu_lively_m05() -> TrainConfig:
    """`cpu-lively-bd32` with RPS's per-second moment term at 0.5 (was 0.2; run
    `cpu-lively-bd32-m05`, MODEL_CARD.md "Choosing on val"): with the tempo warp, over ten eval
    seeds on val FID_k 67.8 -> 56.0, knee-bend range 0.80 -> 0.90x the data's, Div_g 4.08 -> 5.18
    (data 6.64); FID_g 24.2 -> 27.4; but on test FID_k 74.1 -> 86.4 and root speed 0.79 -> 0.71x:
    not shipped. Kept to reproduce and build on; BPS and trajectory as `cpu-lively-bd32`'s."""
    base = cpu_lively_bd32()
    return base.replace(name="cpu-lively-m05", loss=dataclasses.replace(base.loss, moment_weight=0.5))


def tiny() -> TrainConfig:
    pose = PoseEncoderConfig(joint_channels=(8,), part_channels=8, out_dim=8, batch_norm=True)
    audio_b = AudioEncoderConfig(mfcc_dim=8, chroma_dim=4, hidden=8)
    audio_r = AudioEncoderConfig(mfcc_dim=8, chroma_dim=6, hidden=8)
    return TrainConfig(
        name="tiny",
        bps=BpsConfig(noise_dim=4, audio=audio_b, pose=pose,
                      transformer=TransformerConfig(width=16, heads=4, blocks=1, dropout=0.0)),
        rps=RpsConfig(noise_dim=4, audio=audio_r, pose=pose,
                      encoder=TransformerConfig(width=24, heads=8, blocks=1, dropout=0.0),
                      latent=TransformerConfig(width=24, heads=3, blocks=1, dropout=0.0),
                      motion=TransformerConfig(width=24, heads=3, blocks=1, dropout=0.0)),
        disc=DiscriminatorConfig(pose=pose, gru_hidden=8, frame_hidden=2, readout="mean"),
        traj=TrajConfig(pose=pose, encoder=TransformerConfig(width=16, heads=4, blocks=1, dropout=0.0),
                        decoder=TransformerConfig(width=16, heads=1, blocks=1, dropout=0.0)),
        bps_optim=OptimConfig(lr=3e-3, batch_size=8, epochs=30),
        rps_optim=OptimConfig(lr=3e-3, batch_size=8, epochs=30),
        traj_optim=OptimConfig(lr=3e-3, betas=(0.8, 0.99), batch_size=8, epochs=30),
        run=RunConfig(log_every_steps=1),
    )


PRESETS = {"paper": paper, "cpu": cpu, "cpu-moving": cpu_moving, "cpu-lively": cpu_lively, "cpu-lively-dar": cpu_lively_dar,
           "cpu-lively-dbk": cpu_lively_dbk, "cpu-lively-bdadv": cpu_lively_bdadv,
           "cpu-lively-bd32": cpu_lively_bd32, "cpu-lively-m05": cpu_lively_m05,
           "tiny": tiny}


def preset(name: str) -> TrainConfig:
    if name not in PRESETS:
        raise ValueError(f"unknown config {name!r}; should be one of {', '.join(PRESETS)}")
    return PRESETS[name]()
