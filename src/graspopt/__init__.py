"""graspopt: in-hand manipulation planning for redundant fingers with soft fingertips.

The data flows one way, one module per concept::

    hands (URDF generation) -> hand (Pinocchio model, fingers) -> structure (paper finger)
    chain -> kinematics (numpy FK) / symbolic (CasADi FK)
    materials -> contact, affine -> cones (16-line test) -> fingertips -> grasp_equilibrium
    positioning (the closed form), nlp -> grasp -> planner -> domain, continuation -> tasks -> report, plots, cli

SI units everywhere (m, rad, N); millimetres and degrees only at the command line and in
study tables (:mod:`graspopt.units`).
"""

from .calibration import Calibration, calibrate_friction
from .continuation import ContinuationDomain, continuation_domain
from .crossval import cross_validate
from .domain import Theta1Domain, analytic_domain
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
from .grasp import Grasp, beta, initial_grasp
from .grasp_equilibrium import GraspEquilibrium, equilibrium
from .hand import Finger, Hand, load_hand
from .hands import PROTOTYPE, HandParameters, hand_urdf, write_hand_urdf
from .materials import Material, SoftContact, get_material, register_material, resolve_contact
from .objects import Cube, Displacement, Sphere
from .planner import Plan, PlanStep, plan
from .positioning import ClosedFormBatch, ClosedFormResult, FingerSolution, closed_form, closed_form_batch

__version__ = "0.1.0"

__all__ = [
    "PROTOTYPE",
    "Calibration",
    "ContinuationDomain",
    "ClosedFormBatch",
    "ClosedFormResult",
    "Cube",
    "Displacement",
    "Finger",
    "FingerSolution",
    "FrameNotFound",
    "Grasp",
    "GraspEquilibrium",
    "GraspoptError",
    "Hand",
    "HandModelError",
    "HandParameters",
    "InvalidInput",
    "Material",
    "OutsideJointLimits",
    "Plan",
    "PlanStep",
    "SoftContact",
    "SolverFailed",
    "Sphere",
    "Theta1Domain",
    "UnknownMaterial",
    "UnreachableTarget",
    "UnsupportedFingerStructure",
    "analytic_domain",
    "beta",
    "calibrate_friction",
    "closed_form",
    "closed_form_batch",
    "continuation_domain",
    "cross_validate",
    "equilibrium",
    "get_material",
    "hand_urdf",
    "initial_grasp",
    "load_hand",
    "plan",
    "register_material",
    "resolve_contact",
    "write_hand_urdf",
]
