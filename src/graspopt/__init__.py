"""graspopt: in-hand manipulation planning for redundant fingers with soft fingertips.

One subpackage per stage; data flows one way, each stage imports only from those to its left::

    model  ->  contact  ->  solvers  ->  planning  ->  interface      (sim beside interface)

    model      hand (URDF, Pinocchio), generator, structure, chain -> kinematics / symbolic,
               objects, grasp
    contact    materials -> frames, affine -> cones (16-line test), wrench (n fingers, loads)
               -> fingertips -> equilibrium
    solvers    closed_form (eqs. 1-10), nlp (CasADi), crossval
    planning   start (initial grasp) -> planner -> domain, continuation -> calibration, tasks
    interface  cli, report, plots, progress
    sim        MuJoCo re-runs of the plans (the ``sim`` extra); uses planning, not interface

:mod:`graspopt.errors` and :mod:`graspopt.units` serve every stage. The public API is
re-exported here. SI units everywhere (m, rad, N); millimetres and degrees only at the
command line and in study tables (:mod:`graspopt.units`).
"""

from .contact.equilibrium import GraspEquilibrium, equilibrium
from .contact.materials import Material, SoftContact, get_material, register_material, resolve_contact
from .contact.wrench import WrenchEquilibrium, gravity_wrench, wrench_equilibrium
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
from .model.generator import PROTOTYPE, HandParameters, hand_urdf, write_hand_urdf
from .model.grasp import Grasp, beta
from .model.hand import Finger, Hand, load_hand
from .model.objects import Cube, Displacement, Sphere
from .planning.calibration import Calibration, calibrate_friction
from .planning.continuation import ContinuationDomain, continuation_domain
from .planning.domain import Theta1Domain, analytic_domain
from .planning.planner import Plan, PlanStep, plan
from .planning.start import initial_grasp
from .solvers.closed_form import ClosedFormBatch, ClosedFormResult, FingerSolution, closed_form, closed_form_batch
from .solvers.crossval import cross_validate

__version__ = "0.1.0"

__all__ = [
    "WrenchEquilibrium",
    "wrench_equilibrium",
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
    "gravity_wrench",
    "get_material",
    "hand_urdf",
    "initial_grasp",
    "load_hand",
    "plan",
    "register_material",
    "resolve_contact",
    "write_hand_urdf",
]
