"""One critic per module, all behind :class:`Critic`: read CriticData, add to its costs."""

from .base import Critic
from .constraint import ConstraintCritic
from .dynamic_obstacles import DynamicObstaclesCritic
from .goal import GoalCritic
from .goal_angle import GoalAngleCritic
from .obstacles import ObstaclesCritic
from .path_align import PathAlignCritic
from .path_angle import PathAngleCritic
from .path_follow import PathFollowCritic
from .prefer_forward import PreferForwardCritic

__all__ = ["Critic", "ConstraintCritic", "DynamicObstaclesCritic", "GoalCritic",
           "GoalAngleCritic", "ObstaclesCritic", "PathAlignCritic", "PathAngleCritic",
           "PathFollowCritic", "PreferForwardCritic"]
