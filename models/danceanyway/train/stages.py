"""One object per training stage: its networks, optimizers and one training step.

The loop (loop.py) owns data order, checkpoints, logging and distribution; a stage
only knows how to turn a batch of windows into losses and parameter updates.
`self.run[name]` is the module to call: the network itself, or its DDP wrapper.
"""
from __future__ import annotations

from .stage_base import Stage, set_audio_stats
from .stage_bps import BpsStage
from .stage_rps import RpsStage
from .stage_traj import TrajArStage, TrajStage

__all__ = ["STAGE_TYPES", "BpsStage", "RpsStage", "Stage", "TrajArStage", "TrajStage", "set_audio_stats"]

STAGE_TYPES: dict[str, type[Stage]] = {"bps": BpsStage, "rps": RpsStage, "traj": TrajStage, "traj_ar": TrajArStage}
