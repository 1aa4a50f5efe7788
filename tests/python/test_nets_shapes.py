"""Shapes, unit outputs and masking of the networks, and the skeleton graphs they use."""
import dataclasses
import math

import numpy as np
import pytest
import torch

from danceanyway.nets import BeatPoseSynthesis, Discriminator, RepletionGenerator, Skeleton, TrajectoryPredictor
from danceanyway.nets.graph import BODY_PARTS, joint_graph, part_pooling
from danceanyway.nets.layers import turn_about_up
from danceanyway.train.configs import preset, tiny

torch.set_num_threads(1)
SKELETON = Skeleton.canonical()
CFG = tiny()


def _bps_inputs(bsz: int, beats: int, g: torch.Generator) -> dict[str, torch.Tensor]:
    k = CFG.bps.max_beats
    frames = torch.sort(torch.randint(0, 70, (bsz, k), generator=g), dim=1).values
    mask = (torch.arange(k)[None] < beats).float().expand(bsz, k).contiguous()
    frames = frames * mask.long()  # padding 0
    return {"audio": torch.randn(bsz, 70, 73, generator=g), "beat_frames": frames, "beat_mask": mask,
            "seed_poses": torch.randn(bsz, 20, 22, 3, generator=g), "seed_beat_mask": mask * (frames < 20).float(),
            "noise": torch.randn(bsz, k, CFG.bps.noise_dim, generator=g)}


@pytest.mark.parametrize("beats", range(0, 21))
def test_bps_any_number_of_beats(beats: int) -> None:
    torch.manual_seed(0)
    net = BeatPoseSynthesis(SKELETON, CFG.bps).eval()
    out = net(**_bps_inputs(2, beats, torch.Generator().manual_seed(beats)))
    assert out.shape == (2, 20, 22, 3)
    assert torch.isfinite(out).all()
    assert torch.allclose(out.norm(dim=-1), torch.ones(2, 20, 22), atol=1e-5)


def test_bps_padded_slots_do_not_change_real_beats() -> None:
    torch.manual_seed(0)
    net = BeatPoseSynthesis(SKELETON, CFG.bps).eval()
    x = _bps_inputs(1, 5, torch.Generator().manual_seed(3))
    ref = net(**x)
    x["beat_frames"][:, 5:] = 33  # garbage in the padded slots
    x["noise"][:, 5:] = 100.0
    assert torch.allclose(net(**x)[:, :5], ref[:, :5], atol=1e-5)
    x["noise"][:, 2] += 1.0  # but a real token's noise matters
    assert not torch.allclose(net(**x)[:, :5], ref[:, :5], atol=1e-4)


def test_rps_generator_and_discriminator_shapes() -> None:
    torch.manual_seed(0)
    gen, disc = RepletionGenerator(SKELETON, CFG.rps).eval(), Discriminator(SKELETON, CFG.disc).eval()
    poses, z = gen(torch.randn(3, 70, 73), torch.randn(3, 70, 22, 3), torch.ones(3, 70), torch.randn(3, 70, 4))
    assert poses.shape == (3, 70, 22, 3) and z.shape == (3, 70, CFG.rps.latent.width)
    assert torch.allclose(poses.norm(dim=-1), torch.ones(3, 70, 22), atol=1e-5)
    assert disc(poses).shape == (3,)


def test_discriminator_readouts() -> None:
    """'mean' judges every position alike: its readout has frame_hidden weights, not
    T·frame_hidden; a config pickled before the field existed keeps its 'flatten' readout."""
    torch.manual_seed(0)
    mean = Discriminator(SKELETON, CFG.disc)
    flat_cfg = dataclasses.replace(CFG.disc, readout="flatten")
    flat = Discriminator(SKELETON, flat_cfg)
    assert mean.seq_fc.in_features == CFG.disc.frame_hidden
    assert flat.seq_fc.in_features == CFG.disc.window_frames * CFG.disc.frame_hidden
    poses = torch.randn(2, 70, 22, 3)
    assert mean(poses).shape == (2,) and flat(poses).shape == (2,)
    old = dataclasses.replace(CFG.disc)
    del old.__dict__["readout"]  # as unpickled from an older checkpoint
    assert Discriminator(SKELETON, old).seq_fc.in_features == flat.seq_fc.in_features
    with pytest.raises(ValueError, match="readout"):
        dataclasses.replace(CFG.disc, readout="max")


def test_rps_depends_on_noise_and_audio() -> None:
    torch.manual_seed(0)
    gen = RepletionGenerator(SKELETON, CFG.rps).eval()
    args = [torch.randn(1, 70, 73), torch.randn(1, 70, 22, 3), torch.ones(1, 70), torch.randn(1, 70, 4)]
    ref = gen(*args)[0]
    for i in (0, 3):
        changed = list(args)
        changed[i] = changed[i] + 1.0
        assert not torch.allclose(gen(*changed)[0], ref, atol=1e-4)


def test_trajectory_frame_zero_is_zero_and_scaled_to_metres() -> None:
    torch.manual_seed(0)
    traj = TrajectoryPredictor(SKELETON, CFG.traj).eval()
    poses = torch.randn(2, 70, 22, 3)
    unit = traj(poses)
    traj.set_stats(torch.tensor([0.5, 0.1, 2.0]))
    scaled = traj(poses)
    assert scaled.shape == (2, 70, 3)
    assert torch.equal(scaled[:, 0], torch.zeros(2, 3))
    assert torch.allclose(scaled, unit * torch.tensor([0.5, 0.1, 2.0]), atol=1e-6)


def test_trajectory_follows_the_pose_of_each_frame() -> None:
    torch.manual_seed(0)
    traj = TrajectoryPredictor(SKELETON, CFG.traj).eval()
    poses = torch.randn(1, 70, 22, 3)
    changed = poses.clone()
    changed[:, 40] += 1.0
    diff = (traj(changed) - traj(poses)).abs().sum(dim=-1)[0]
    assert diff[40] > 1e-4


def test_canonical_heading_trajectory_turns_with_the_dancer() -> None:
    """Turning the input poses about the vertical axis turns the predicted displacements
    by the same angle (exactly, up to rounding), and frame 0 stays zero."""
    torch.manual_seed(0)
    traj = TrajectoryPredictor(SKELETON, dataclasses.replace(CFG.traj, canonical_heading=True)).eval()
    traj.set_stats(torch.tensor([0.02, 0.005, 0.03]))
    poses = torch.nn.functional.normalize(torch.randn(2, 70, 22, 3), dim=-1)
    for angle in (0.7, 2.5, -1.9):
        heading = torch.tensor([math.cos(angle), math.sin(angle)]).expand(2, 1, 2)
        with torch.no_grad():
            base, turned = traj(poses), traj(turn_about_up(poses, heading.unsqueeze(2)))
        assert torch.equal(turned[:, 0], torch.zeros(2, 3))
        assert torch.allclose(turn_about_up(base, heading), turned, atol=1e-5)
        assert base.abs().max() > 1e-3  # not trivially zero
    # The turn is a rotation: it keeps lengths and the vertical component, and inverts.
    v = torch.randn(5, 3)
    h = torch.tensor([[0.6, 0.8]]).expand(5, 2)
    t = turn_about_up(v, h)
    assert torch.allclose(t.norm(dim=-1), v.norm(dim=-1), atol=1e-6) and torch.equal(t[:, 1], v[:, 1])
    assert torch.allclose(turn_about_up(t, h, inverse=True), v, atol=1e-6)
    assert torch.allclose(turn_about_up(torch.tensor([[0.6, 0.0, 0.8]]), h[:1]), torch.tensor([[1.0, 0.0, 0.0]]))
    with pytest.raises(ValueError, match="non-autoregressive"):
        TrajectoryPredictor(SKELETON, dataclasses.replace(CFG.traj, canonical_heading=True, autoregressive=True))


def test_canonical_heading_bps_turns_with_the_seed() -> None:
    """Turning the seed about the vertical axis turns every beat pose by the same angle."""
    cfg = dataclasses.replace(CFG.bps, canonical_heading=True, residual_seed=True)
    torch.manual_seed(0)
    net = BeatPoseSynthesis(SKELETON, cfg).eval()
    torch.nn.init.normal_(net.out.weight, std=0.1)  # residual_seed starts at zero
    x = _bps_inputs(2, 12, torch.Generator().manual_seed(3))
    for angle in (0.4, -2.2):
        heading = torch.tensor([math.cos(angle), math.sin(angle)]).expand(2, 1, 1, 2)
        turned = dict(x, seed_poses=turn_about_up(x["seed_poses"], heading))
        with torch.no_grad():
            base, out = net(**x), net(**turned)
        assert torch.allclose(turn_about_up(base, heading), out, atol=1e-5)
        assert not torch.allclose(base, out, atol=1e-3)


def test_joint_graph_partitions() -> None:
    a = joint_graph(SKELETON)  # (3, J, J)
    j = SKELETON.num_joints
    assert a.shape == (3, j, j)
    assert (np.diag(a[0]) > 0).all() and np.allclose(np.diag(a[1]), 0) and np.allclose(np.diag(a[2]), 0)
    knee, hip = SKELETON.joint("right_knee"), SKELETON.joint("right_hip")
    assert a[1, hip, knee] > 0 and a[2, knee, hip] > 0  # hip is closer to the root than the knee
    assert a[:, SKELETON.joint("right_ankle"), hip].sum() > 0  # two hops
    assert a[:, SKELETON.joint("right_heel"), hip].sum() == 0  # three hops: not a neighbour
    assert np.allclose(a.sum(axis=(0, 1)), 1.0)  # every node averages over its neighbours


def test_body_parts_cover_the_skeleton() -> None:
    pool = part_pooling(SKELETON)
    assert pool.shape == (SKELETON.num_joints, len(BODY_PARTS))
    assert (pool > 0).sum(axis=1).tolist() == [1] * SKELETON.num_joints
    assert SKELETON.body_part(SKELETON.joint("left_toe")) == "left_leg"
    assert SKELETON.body_part(SKELETON.joint("right_hand_extra")) == "right_arm"


def test_autoregressive_trajectory_feeds_back_its_own_output() -> None:
    """Free-running decoding equals teacher forcing with its own output (causality)."""
    torch.manual_seed(0)
    traj = TrajectoryPredictor(SKELETON, dataclasses.replace(CFG.traj, autoregressive=True)).eval()
    traj.set_stats(torch.tensor([0.02, 0.01, 0.03]))
    poses = torch.randn(2, 70, 22, 3)
    with torch.no_grad():
        free = traj(poses)
        forced = traj(poses, teacher=free)
        other = traj(poses, teacher=torch.randn(2, 70, 3) * 0.05)
    assert free.shape == (2, 70, 3) and torch.equal(free[:, 0], torch.zeros(2, 3))
    assert torch.allclose(free, forced, atol=1e-5)
    assert not torch.allclose(free[:, 2:], other[:, 2:], atol=1e-4)  # the fed-back displacements matter


@pytest.mark.parametrize("name", ["cpu", "paper"])
def test_shipped_networks_fit_the_15_mb_budget(name: str) -> None:
    c = preset(name)
    nets = (BeatPoseSynthesis(SKELETON, c.bps), RepletionGenerator(SKELETON, c.rps), TrajectoryPredictor(SKELETON, c.traj))
    tensors = [t for n in nets for t in list(n.parameters()) + list(n.buffers()) if t.is_floating_point()]
    assert 4 * sum(t.numel() for t in tensors) <= 15e6


def test_rps_residual_interpolation_starts_at_the_interpolation_of_the_key_poses() -> None:
    torch.manual_seed(0)
    gen = RepletionGenerator(SKELETON, dataclasses.replace(CFG.rps, residual_interpolation=True)).eval()
    a, b = torch.randn(22, 3), torch.randn(22, 3)
    x, m = torch.zeros(1, 70, 22, 3), torch.zeros(1, 70)
    x[0, 10], x[0, 20], m[0, 10], m[0, 20] = a, b, 1.0, 1.0
    inter = gen.interpolate(x, m).reshape(70, 22, 3)
    assert torch.allclose(inter[5], a) and torch.allclose(inter[10], a)  # held before the first key
    assert torch.allclose(inter[12], 0.8 * a + 0.2 * b, atol=1e-6)
    assert torch.allclose(inter[20], b) and torch.allclose(inter[69], b)  # held after the last key
    out, _ = gen(torch.randn(1, 70, 73), x, m, torch.randn(1, 70, CFG.rps.noise_dim))
    assert torch.allclose(out[0], inter / inter.norm(dim=-1, keepdim=True), atol=1e-5)


def test_bps_residual_seed_starts_by_holding_the_seed() -> None:
    torch.manual_seed(0)
    net = BeatPoseSynthesis(SKELETON, dataclasses.replace(CFG.bps, residual_seed=True)).eval()
    x = _bps_inputs(2, 6, torch.Generator().manual_seed(5))
    x["seed_poses"] = x["seed_poses"] / x["seed_poses"].norm(dim=-1, keepdim=True)
    x["beat_frames"][:, :6] = torch.tensor([3, 11, 19, 20, 40, 69])
    x["seed_beat_mask"] = x["beat_mask"] * (x["beat_frames"] < 20).float()
    out = net(**x)
    for slot, frame in enumerate([3, 11, 19]):
        assert torch.allclose(out[:, slot], x["seed_poses"][:, frame], atol=1e-5)
    for slot in (3, 4, 5):
        assert torch.allclose(out[:, slot], x["seed_poses"][:, 19], atol=1e-5)
    torch.nn.init.normal_(net.out.weight, std=0.1)
    assert not torch.allclose(net(**x)[:, 0], x["seed_poses"][:, 3], atol=1e-3)
