"""The ``sim`` section of config/params.yaml: the lockstep bench's control period and the robot,
lidar and real-time service parameters the simulator proper and its bench share."""

from __future__ import annotations

from dataclasses import dataclass

from dompi.config import load, param

from .lidar import LidarParams
from .robot import RobotParams
from .service_params import SimServiceParams


@dataclass(frozen=True)
class SimConfig:
    """The ``sim`` section of config/params.yaml."""

    control_dt_s: float = param(0.05, gt=0.0)
    counterfactual_horizon_s: float = param(10.0, gt=0.0)
    robot: RobotParams = param(RobotParams())
    lidar: LidarParams = param(LidarParams())
    service: SimServiceParams = param(SimServiceParams())


def load_config() -> SimConfig:
    return load().section("sim", SimConfig)
