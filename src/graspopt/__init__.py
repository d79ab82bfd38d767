"""graspopt: in-hand manipulation planning for redundant fingers with soft fingertips."""

from .errors import (
    FrameNotFound,
    GraspoptError,
    HandModelError,
    InvalidInput,
    OutsideJointLimits,
    SolverFailed,
    UnknownMaterial,
    UnreachableTarget,
    UnsupportedFingerStructure,
)
from .hands import PROTOTYPE, HandParameters, hand_urdf, write_hand_urdf

__version__ = "0.1.0"
