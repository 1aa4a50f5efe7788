"""Loss terms on joint positions rather than bone directions (issue 16: dull, averaged motion).

- `fk_position_loss`: L1 on root-relative joint positions rebuilt by forward kinematics,
  so a thigh (0.48 m, moving every joint below it) weighs more than a 12 cm hand marker.
- `moment_loss`: per window (or per stretch of `segment` frames) and joint, the RMS speed
  and the mean absolute acceleration against the target's. A per-frame L1/L2 loss has the
  average motion as its optimum, which for uncertain steps is a dancer who barely moves;
  matching the moments does not (kinetic FID is built from these same energies). Over a
  whole window the term can be met by one burst at a fixed frame (the cpu-moving run did
  exactly that, MODEL_CARD.md "Livelier motion"); per 1 s stretch a burst overshoots its
  own stretch and leaves the others short, so the energy has to be spread like the data's.
- `beat_change_loss` (BPS): per window and joint, the mean distance a joint moves from one
  beat pose to the next, against the target's. RPS given the true beat poses moves at
  0.91× the data's joint speed on val, given BPS's at 0.59×: BPS's poses change 0.58× as
  much from beat to beat as the dancers' (the best-of-draws pick still averages), so the
  dull motion starts there.
- `contact_slide_loss` (trajectory): where the ground truth has a stance foot in contact,
  the predicted root displacement plus the foot's root-relative displacement (its world
  displacement) should be zero horizontally: the root travels the way the stepping feet
  carry it. Regression alone shrinks the root speed (0.32 m/s predicted from true poses
  against 0.52 m/s).
- `root_speed_loss` (trajectory): the window's mean horizontal root speed against the target's.
- `foot_shape_loss` (RPS): how far each foot is outside the capture's shape (the angle
  between ankle→heel and heel→toe, and between shin and sole, eval/foot_shape.py), in
  cosines: the networks fold the foot into a stick in 45 % of the val frames, a shape no
  real foot takes, which the engine can correct (`export --foot-shape`) only after the fact.

Every term is a LossConfig switch (weight 0 = the paper's configuration).
"""
from __future__ import annotations

import torch

from danceanyway.nets import Skeleton

# Foot speed under which a stance foot counts as in contact (EDGE's ~0.3 m/s; 10 fps frames).
CONTACT_SPEED_M_PER_FRAME = 0.03
# Beat-to-beat joint changes are compared in units of this (metres): about half the data's
# mean (0.21 m on val), so the term is O(1) when the poses barely change.
BEAT_CHANGE_SCALE_M = 0.1
# Speeds and accelerations are compared in units of this (m/frame at 10 fps): a typical
# joint speed in the data, so the moment terms are O(1) when the motion is far off.
MOMENT_SCALE_M_PER_FRAME = 0.05


class Kinematics:
    """Forward kinematics of unit bones with the dataset's mean bone lengths, as one matmul."""

    def __init__(self, skeleton: Skeleton) -> None:
        if not skeleton.bone_lengths:
            raise ValueError("skeleton: bone lengths are needed for position losses (skeleton.json boneLengths)")
        children = skeleton.bone_children
        ancestry = torch.zeros(skeleton.num_joints, skeleton.num_bones)
        for joint in range(skeleton.num_joints):
            j = joint
            while skeleton.parents[j] >= 0:
                ancestry[joint, children.index(j)] = 1.0
                j = skeleton.parents[j]
        self.ancestry = ancestry * torch.tensor(skeleton.bone_lengths, dtype=torch.float32)[None]  # (J, bones)
        feet = [[skeleton.joint(f"{side}_{p}") for p in ("ankle", "heel", "toe")] for side in ("right", "left")]
        self.feet = torch.tensor(feet)  # (2 sides, 3 points)

    def positions(self, poses: torch.Tensor) -> torch.Tensor:
        """(B, T, bones, 3) unit bones → (B, T, J, 3) root-relative joints, metres."""
        return torch.einsum("jb,ntbc->ntjc", self.ancestry.to(poses.device), poses)


def fk_position_loss(pred: torch.Tensor, target: torch.Tensor, mask: torch.Tensor, kin: Kinematics,
                     per_sample: bool = False) -> torch.Tensor:
    """Mean L1 of root-relative joint positions over the real frames/beats of mask (B, T)
    (metres ×10, so it is O(0.1–1)); scalar or (B,)."""
    diff = (kin.positions(pred) - kin.positions(target)).abs().mean(dim=(2, 3)) * 10.0  # (B, T)
    if per_sample:
        return (diff * mask).sum(1) / mask.sum(1).clamp_min(1.0)
    return (diff * mask).sum() / mask.sum().clamp_min(1.0)


def _segments(x: torch.Tensor, segment: int) -> torch.Tensor:
    """(B, T, ...) → (B, S, segment, ...): consecutive stretches (a shorter tail is dropped;
    segment 0 or ≥ T: the whole window as one stretch)."""
    frames = x.shape[1]
    if segment <= 0 or segment >= frames:
        return x.unsqueeze(1)
    count = frames // segment
    return x[:, :count * segment].reshape(x.shape[0], count, segment, *x.shape[2:])


def _moments(positions: torch.Tensor, segment: int = 0) -> tuple[torch.Tensor, torch.Tensor]:
    """(B, T, J, 3) → per window, stretch and joint: RMS speed (B, S, J) and mean
    |acceleration| (B, S, J); velocities and accelerations are taken over the whole
    window first, then cut into stretches."""
    vel = positions[:, 1:] - positions[:, :-1]
    acc = vel[:, 1:] - vel[:, :-1]
    speed = (_segments(vel.square().sum(-1), segment).mean(2) + 1e-10).sqrt()
    return speed, _segments(acc.norm(dim=-1), segment).mean(2)


def moment_loss(pred: torch.Tensor, target: torch.Tensor, kin: Kinematics, segment: int = 0,
                per_sample: bool = False) -> torch.Tensor:
    """|RMS speed − target's| + |mean |acc| − target's|, per joint and window (segment 0)
    or per stretch of `segment` frames, in units of a typical joint speed; poses
    (B, T, bones, 3); scalar or (B,)."""
    sp, ap = _moments(kin.positions(pred), segment)
    st, at = _moments(kin.positions(target), segment)
    gap = ((sp - st).abs() + (ap - at).abs()) / MOMENT_SCALE_M_PER_FRAME  # (B, S, J)
    return gap.mean(dim=(1, 2)) if per_sample else gap.mean()


def _beat_changes(positions: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """(B, K, J, 3) beat poses' joints, (B, K) real-beat mask → per window and joint the mean
    distance between consecutive real beats (B, J)."""
    step = (positions[:, 1:] - positions[:, :-1]).norm(dim=-1)  # (B, K−1, J)
    pair = (mask[:, 1:] * mask[:, :-1])[..., None]
    return (step * pair).sum(1) / pair.sum(1).clamp_min(1.0)


def beat_change_loss(pred: torch.Tensor, target: torch.Tensor, mask: torch.Tensor, kin: Kinematics,
                     per_sample: bool = False) -> torch.Tensor:
    """|mean beat-to-beat joint change − target's| per joint, in BEAT_CHANGE_SCALE_M units;
    beat poses (B, K, bones, 3), mask (B, K); scalar or (B,)."""
    gap = (_beat_changes(kin.positions(pred), mask) - _beat_changes(kin.positions(target), mask)).abs()
    per = gap.mean(1) / BEAT_CHANGE_SCALE_M
    return per if per_sample else per.mean()


def stance_contacts(poses: torch.Tensor, root_disp: torch.Tensor, kin: Kinematics) -> tuple[torch.Tensor, torch.Tensor]:
    """The stance foot's root-relative horizontal displacement per frame (B, T−1, 2) and
    whether it is in contact (B, T−1): the lower foot, moving under the contact speed in
    the world. From the ground truth (no gradient)."""
    with torch.no_grad():
        pos = kin.positions(poses)  # (B, T, J, 3)
        feet = pos[:, :, kin.feet.to(poses.device)]  # (B, T, 2, 3, 3)
        foot = feet.mean(dim=3)  # (B, T, 2, 3) the mean of ankle, heel and toe per side
        stance = feet[..., 1].amin(dim=3).argmin(dim=2)  # (B, T) the side with the lower point
        rel = foot[:, 1:] - foot[:, :-1]  # (B, T−1, 2, 3)
        world = rel + root_disp[:, 1:, None]  # world displacement of each foot
        side = stance[:, 1:, None, None].expand(-1, -1, 1, 3)
        rel_stance = rel.gather(2, side).squeeze(2)[..., [0, 2]]
        world_stance = world.gather(2, side).squeeze(2)[..., [0, 2]]
        contact = world_stance.norm(dim=-1) < CONTACT_SPEED_M_PER_FRAME
    return rel_stance, contact.float()


def contact_slide_loss(pred_disp: torch.Tensor, poses: torch.Tensor, root_disp: torch.Tensor, kin: Kinematics,
                       disp_std: torch.Tensor) -> torch.Tensor:
    """Mean |horizontal world displacement| of the stance foot at the ground truth's contact
    frames, with the predicted root; in the displacement's std units. pred_disp (B, T, 3)."""
    rel, contact = stance_contacts(poses, root_disp, kin)
    slide = (pred_disp[:, 1:, [0, 2]] + rel) / disp_std[[0, 2]].to(pred_disp.device)
    return (slide.norm(dim=-1) * contact).sum() / contact.sum().clamp_min(1.0)


def root_speed_loss(pred_disp: torch.Tensor, root_disp: torch.Tensor, disp_std: torch.Tensor) -> torch.Tensor:
    """|mean horizontal root speed − target's| per window, in std units."""
    scale = disp_std[[0, 2]].norm().to(pred_disp.device)
    speed_p = pred_disp[:, 1:, [0, 2]].norm(dim=-1).mean(1)
    speed_t = root_disp[:, 1:, [0, 2]].norm(dim=-1).mean(1)
    return (speed_p - speed_t).abs().mean() / scale


def foot_cosines(shape) -> tuple[float, float, float]:
    """(cos of the most foot angle, cos of the least, cos of the least shin–sole angle) of an
    eval.foot_shape.FootShape: a foot is in shape when its cosines lie inside them."""
    import math
    lo, hi = shape.foot_angle_deg
    return math.cos(math.radians(hi)), math.cos(math.radians(lo)), math.cos(math.radians(shape.min_shin_sole_deg))


def foot_shape_loss(pred: torch.Tensor, feet: list, cosines: tuple[float, float, float],
                    per_sample: bool = False) -> torch.Tensor:
    """Mean over frames and both feet of how far the foot's cosines leave the capture's
    ranges (0 inside): relu(cos − cos least angle) + relu(cos most angle − cos) for the
    ankle→heel/heel→toe angle, relu(cos − cos least) for shin–sole; poses (B, T, bones, 3);
    ×10 so the term is O(0.1–1) for folded feet; scalar or (B,)."""
    cos_hi, cos_lo, cos_flex = cosines
    gap = pred.new_zeros(pred.shape[:2])
    for f in feet:
        u, v, shin = (torch.nn.functional.normalize(pred[:, :, b], dim=-1) for b in (f.heel, f.toe, f.shin))
        c = (u * v).sum(-1)
        gap = gap + torch.relu(c - cos_lo) + torch.relu(cos_hi - c) + torch.relu((shin * v).sum(-1) - cos_flex)
    gap = gap * (10.0 / len(feet))
    return gap.mean(1) if per_sample else gap.mean()
