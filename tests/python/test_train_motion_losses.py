"""Issue 16's position losses (train/motion_losses.py): forward kinematics, moments, contacts."""
import numpy as np
import torch

from danceanyway.data.skeleton import REFERENCE_BONE_LENGTHS_M, forward_kinematics, unit_bones
from danceanyway.nets import Skeleton
from danceanyway.train import motion_losses as M
from data_synth import dancer_cm

SKELETON = Skeleton.canonical(tuple(REFERENCE_BONE_LENGTHS_M))


def _dance(frames: int = 70, fps: float = 10.0, phase: float = 0.0) -> tuple[torch.Tensor, torch.Tensor]:
    """(poses (1, T, 22, 3), root displacement (1, T, 3)) of the synthetic dancer."""
    center, rel = dancer_cm(frames, fps, phase)
    pos = (center[:, None] + rel) / 100.0
    poses = torch.tensor(unit_bones(pos), dtype=torch.float32)[None]
    root = pos[:, 2]
    disp = np.zeros_like(root)
    disp[1:] = np.diff(root, axis=0)
    return poses, torch.tensor(disp, dtype=torch.float32)[None]


def test_kinematics_matches_numpy_forward_kinematics():
    poses, _ = _dance()
    kin = M.Kinematics(SKELETON)
    ours = kin.positions(poses)[0].numpy()
    ref = forward_kinematics(poses[0].numpy(), np.asarray(REFERENCE_BONE_LENGTHS_M, np.float32), np.zeros((70, 3), np.float32))
    np.testing.assert_allclose(ours, ref, atol=1e-5)


def test_fk_loss_weighs_a_thigh_more_than_a_hand_marker():
    poses, _ = _dance()
    kin = M.Kinematics(SKELETON)
    mask = torch.ones(1, 70)

    def bent(child: str) -> torch.Tensor:
        p = poses.clone()
        b = SKELETON.bone_of(child)
        p[:, :, b] = torch.nn.functional.normalize(p[:, :, b] + torch.tensor([0.3, 0.0, 0.0]), dim=-1)
        return p

    thigh = M.fk_position_loss(bent("right_knee"), poses, mask, kin)
    hand = M.fk_position_loss(bent("right_hand_extra"), poses, mask, kin)
    assert thigh > 3 * hand > 0
    assert M.fk_position_loss(poses, poses, mask, kin) == 0
    masked = mask.clone()
    masked[:, 10:] = 0
    late = poses.clone()
    late[:, 10:] = bent("right_knee")[:, 10:]
    assert M.fk_position_loss(late, poses, masked, kin) == 0


def test_moment_loss_is_not_met_by_the_average_motion():
    """The average pose held still (what a per-frame loss drifts to when the step is
    uncertain) scores far worse than the same dance 0.3 s late, though its per-frame
    error is smaller: the point of the term."""
    kin = M.Kinematics(SKELETON)
    long, _ = _dance(80)
    target, late = long[:, :70], long[:, 3:73]
    still = torch.nn.functional.normalize(target.mean(dim=1, keepdim=True), dim=-1).expand_as(target)
    assert M.moment_loss(target, target, kin) < 1e-6
    assert M.moment_loss(still, target, kin) > 3 * M.moment_loss(late, target, kin)


def test_moment_loss_penalises_jitter():
    kin = M.Kinematics(SKELETON)
    a, _ = _dance()
    noisy = torch.nn.functional.normalize(a + 0.05 * torch.randn(a.shape, generator=torch.Generator().manual_seed(0)), dim=-1)
    assert M.moment_loss(noisy, a, kin) > 0.5


def test_contact_labels_and_slide_loss():
    """A fixed pose: with a still root its feet are planted (every frame a contact, and
    any predicted root motion slides them); carried by a moving root they are not."""
    kin = M.Kinematics(SKELETON)
    frames = 40
    poses, _ = _dance(frames)
    poses = poses[:, :1].repeat(1, frames, 1, 1)
    moving = torch.zeros(1, frames, 3)
    moving[:, 1:, 0] = 0.05  # 0.5 m/s: above the 0.3 m/s contact speed
    still = torch.zeros(1, frames, 3)
    _, contact = M.stance_contacts(poses, moving, kin)
    assert contact.sum() == 0
    rel, contact = M.stance_contacts(poses, still, kin)
    assert contact.mean() == 1 and rel.abs().max() < 1e-6
    std = torch.tensor([0.02, 0.01, 0.02])
    assert M.contact_slide_loss(still, poses, still, kin, std) < 1e-6
    assert M.contact_slide_loss(moving, poses, still, kin, std) > 2.0  # 0.05 m/frame over a 0.02 std
    assert M.contact_slide_loss(moving, poses, moving, kin, std) == 0  # no contacts to hold


def test_root_speed_loss_sees_a_shrunk_root():
    _, disp = _dance()
    std = torch.tensor([0.02, 0.01, 0.02])
    assert M.root_speed_loss(disp, disp, std) < 1e-7
    assert M.root_speed_loss(0.5 * disp, disp, std) > 0.1


def test_segment_moments_see_a_burst_that_the_window_moments_miss():
    """Held still for three quarters of the window, then the dance at twice its speed: the
    window's RMS speed is about the target's (2 × √¼), so the whole-window term is nearly
    met by the burst; matched per 1 s stretch it is not (the cpu-moving run's failure)."""
    kin = M.Kinematics(SKELETON)
    long, _ = _dance(140)
    target = long[:, :68]
    burst = torch.cat([target[:, :1].expand(-1, 51, -1, -1), long[:, 0:34:2]], dim=1)
    assert burst.shape == target.shape
    whole, per_second = M.moment_loss(burst, target, kin), M.moment_loss(burst, target, kin, segment=10)
    assert per_second > 2 * whole
    assert M.moment_loss(target, target, kin, segment=10) < 1e-6
    # A shorter tail than the segment is dropped, and segment ≥ T is the whole window.
    assert torch.isclose(M.moment_loss(burst, target, kin, segment=68), whole)
    assert M._segments(torch.zeros(2, 67, 5), 10).shape == (2, 6, 10, 5)


def test_beat_change_loss_sees_beat_poses_that_barely_change():
    """Beat poses pulled halfway to their window mean (BPS's averaging) change half as much
    from beat to beat: the term sees it; the same poses score 0; padded beats do not count."""
    kin = M.Kinematics(SKELETON)
    poses, _ = _dance(70)
    beats = poses[:, ::5]  # (1, 14, bones, 3): a beat every 0.5 s
    mean = beats.mean(dim=1, keepdim=True)
    dull = torch.nn.functional.normalize(0.5 * beats + 0.5 * mean, dim=-1)
    mask = torch.ones(1, beats.shape[1])
    assert M.beat_change_loss(beats, beats, mask, kin) < 1e-6
    still = torch.nn.functional.normalize(mean, dim=-1).expand_as(beats)
    held, halved = M.beat_change_loss(still, beats, mask, kin), M.beat_change_loss(dull, beats, mask, kin)
    assert held > 0.2  # the synthetic dancer's joints move ~2–5 cm from beat to beat
    assert 0.3 < halved / held < 0.7
    padded = torch.cat([beats, dull], dim=1)
    real = torch.cat([mask, torch.zeros_like(mask)], dim=1)
    assert M.beat_change_loss(padded, torch.cat([beats, beats], dim=1), real, kin) < 1e-6
    assert M.beat_change_loss(dull, beats, mask, kin, per_sample=True).shape == (1,)


def test_moment_loss_per_window_for_best_of_draws():
    """per_sample gives each window its own moment gap (what RPS's best-of-draws picks by):
    the still window scores worse than the late one, and their mean is the batch's figure."""
    kin = M.Kinematics(SKELETON)
    long, _ = _dance(80)
    target, late = long[:, :70], long[:, 3:73]
    still = torch.nn.functional.normalize(target.mean(dim=1, keepdim=True), dim=-1).expand_as(target)
    pred, tgt = torch.cat([still, late]), torch.cat([target, target])
    per = M.moment_loss(pred, tgt, kin, segment=10, per_sample=True)
    assert per.shape == (2,) and per[0] > 3 * per[1]
    assert torch.isclose(per.mean(), M.moment_loss(pred, tgt, kin, segment=10))


def test_foot_shape_loss_is_zero_for_real_feet_and_sees_a_folded_foot():
    """The synthetic dancer's feet are rigid (in shape: 0); folding one foot's heel→toe bone
    onto its ankle→heel bone (a stick pointing down) gives a positive, differentiable term."""
    from danceanyway.eval import foot_shape as FS

    poses, _ = _dance()
    feet = FS.foot_bones(SKELETON.names, SKELETON.bone_children, SKELETON.bone_lengths)
    shape = FS.measure([poses[0].numpy()], feet)
    wide = FS.FootShape((shape.foot_angle_deg[0] - 1, shape.foot_angle_deg[1] + 1), shape.min_shin_sole_deg - 1)
    cosines = M.foot_cosines(wide)
    assert M.foot_shape_loss(poses, feet, cosines).item() == 0.0
    folded = poses.clone().requires_grad_(False)
    f = feet[0]
    folded[:, :, f.toe] = folded[:, :, f.heel]
    folded.requires_grad_(True)
    loss = M.foot_shape_loss(folded, feet, cosines, per_sample=True)
    assert loss.shape == (1,) and loss.item() > 0.1
    loss.sum().backward()
    assert torch.isfinite(folded.grad).all() and folded.grad[:, :, f.toe].abs().sum() > 0
