"""Inverse kinematics: damped least squares on weighted, prioritized effector tasks."""

from .solver import IKOptions as IKOptions
from .solver import IKResult as IKResult
from .solver import TaskResidual as TaskResidual
from .solver import solve_ik as solve_ik
from .targets import IKTarget as IKTarget
from .tasks import FrameTask as FrameTask

__all__ = ["FrameTask", "IKOptions", "IKResult", "IKTarget", "TaskResidual", "solve_ik"]
