"""The parametric digital human: anthropometry, skeleton, Pinocchio model, IK, static dynamics.

This package knows bodies. It never imports viser or :mod:`app`.
"""

from .anthropometry import Anthropometry as Anthropometry
from .body_dimension_table import BodyDimensionTableError as BodyDimensionTableError
from .body_dimension_table import DimensionRegression as DimensionRegression
from .body_shape import BodyShape as BodyShape
from .errors import DataTableError as DataTableError
from .errors import FrameNotFoundError as FrameNotFoundError
from .errors import HumanModelError as HumanModelError
from .errors import InvalidAnthropometryError as InvalidAnthropometryError
from .errors import InvalidLoadError as InvalidLoadError
from .errors import InvalidPostureError as InvalidPostureError
from .errors import InvalidTargetError as InvalidTargetError
from .grip import GRIP_DIAMETER_M as GRIP_DIAMETER_M
from .grip import GripCylinder as GripCylinder
from .grip import grip_axis_local as grip_axis_local
from .grip import grip_cylinder as grip_cylinder
from .kinematics import KinematicBatch as KinematicBatch
from .kinematics import KinematicSnapshot as KinematicSnapshot
from .kinematics import KinematicState as KinematicState
from .kinematics import MissingJacobianError as MissingJacobianError
from .model import HumanModel as HumanModel
from .model import SegmentBody as SegmentBody
from .posture import Posture as Posture
from .reach import ReachEnvelope as ReachEnvelope
from .reach import reach_envelope as reach_envelope
from .segments import BodyDimensions as BodyDimensions
from .strength import JointStrengthModel as JointStrengthModel
from .strength import StrengthEstimate as StrengthEstimate
from .strength import StrengthTables as StrengthTables
from .strength import load_strength_tables as load_strength_tables

__all__ = [
    "GRIP_DIAMETER_M",
    "Anthropometry",
    "BodyDimensionTableError",
    "BodyDimensions",
    "BodyShape",
    "DimensionRegression",
    "DataTableError",
    "FrameNotFoundError",
    "GripCylinder",
    "HumanModel",
    "HumanModelError",
    "InvalidAnthropometryError",
    "InvalidLoadError",
    "InvalidPostureError",
    "InvalidTargetError",
    "JointStrengthModel",
    "KinematicBatch",
    "KinematicSnapshot",
    "KinematicState",
    "MissingJacobianError",
    "Posture",
    "ReachEnvelope",
    "SegmentBody",
    "StrengthEstimate",
    "StrengthTables",
    "grip_axis_local",
    "grip_cylinder",
    "load_strength_tables",
    "reach_envelope",
]
