"""Untrained tiny networks as an export's NetSet, for the export tests."""
import torch

from danceanyway.export.artifacts import TrainingInfo
from danceanyway.export.pipeline import NetSet
from danceanyway.nets import BeatPoseSynthesis, RepletionGenerator, Skeleton, TrajectoryPredictor
from danceanyway.train.configs import tiny


def tiny_net_set(residual: bool = False) -> NetSet:
    """The tiny config's three networks in eval mode (seeded); `residual`: the residual and
    canonical-heading variants of BPS, RPS and the trajectory network."""
    torch.manual_seed(0)
    cfg = tiny()
    cfg.rps.residual_interpolation = cfg.bps.residual_seed = residual
    cfg.bps.canonical_heading = cfg.traj.canonical_heading = residual
    skeleton = Skeleton.canonical(tuple(0.1 + 0.01 * i for i in range(22)))
    return NetSet(skeleton, BeatPoseSynthesis(skeleton, cfg.bps).eval(), RepletionGenerator(skeleton, cfg.rps).eval(),
                  TrajectoryPredictor(skeleton, cfg.traj).eval(),
                  TrainingInfo(data="untrained", config="tiny", epochs={"bps": 0, "rps": 0, "traj": 0}, date="2026-01-01"),
                  None)
