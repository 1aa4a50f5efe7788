"""The DanceAnyWay networks: BPS, the RPS generator and discriminator, the trajectory predictor."""
from .bps import BeatDiscriminator, BeatPoseSynthesis, BpsConfig
from .graph import Skeleton
from .layers import AudioEncoderConfig, TransformerConfig
from .pose_encoder import PoseEncoder, PoseEncoderConfig
from .rps import Discriminator, DiscriminatorConfig, RepletionGenerator, RpsConfig
from .traj import TrajConfig, TrajectoryPredictor

__all__ = [
    "AudioEncoderConfig", "BeatDiscriminator", "BeatPoseSynthesis", "BpsConfig", "Discriminator", "DiscriminatorConfig",
    "PoseEncoder", "PoseEncoderConfig", "RepletionGenerator", "RpsConfig", "Skeleton",
    "TrajConfig", "TrajectoryPredictor", "TransformerConfig",
]
