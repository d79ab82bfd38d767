"""graspopt: in-hand manipulation planning for redundant fingers with soft fingertips.

One subpackage per stage; data flows one way, each stage imports only from those to its left::

    model  ->  contact  ->  solvers  ->  planning  ->  interface      (sim beside interface)

    model      urdf_checks, urdf_rules -> hand (Pinocchio), locking, tips, generator,
               structure, chain -> kinematics / symbolic, objects, grasp
    contact    materials -> frames, affine -> lines (16-line kernel) -> cones (16-line test),
               wrench (n fingers, loads) -> fingertips -> equilibrium
    solvers    closed_form (eqs. 1-10), polish, nlp (CasADi), crossval
    planning   start (initial grasp), synthesis, ring -> planner (stops) -> domain, continuation
               -> calibration, tasks
    interface  cli, options, outputs, report, plots, progress
    sim        MuJoCo re-runs of the plans (the ``sim`` extra); uses planning, not interface

:mod:`graspopt.errors`, :mod:`graspopt.units` and :mod:`graspopt.checks` serve every stage. The public API is
re-exported here. SI units everywhere (m, rad, N); millimetres and degrees only at the
command line and in study tables (:mod:`graspopt.units`).
"""

from __future__ import annotations

import importlib

#: Public name -> the module that defines it. Imported on first access (PEP 562), so that
#: ``import graspopt`` and ``graspopt --help`` load neither Pinocchio nor CasADi nor yourdfpy;
#: ``from graspopt import X`` and ``graspopt.X`` work as with eager imports.
_EXPORTS = {
    "GraspEquilibrium": ".contact.equilibrium",
    "equilibrium": ".contact.equilibrium",
    "Material": ".contact.materials",
    "SoftContact": ".contact.materials",
    "get_material": ".contact.materials",
    "register_material": ".contact.materials",
    "resolve_contact": ".contact.materials",
    "WrenchEquilibrium": ".contact.wrench",
    "gravity_wrench": ".contact.wrench",
    "wrench_equilibrium": ".contact.wrench",
    "FrameNotFound": ".errors",
    "GraspNotFound": ".errors",
    "GraspoptError": ".errors",
    "HandModelError": ".errors",
    "InvalidInput": ".errors",
    "OutsideJointLimits": ".errors",
    "SolverFailed": ".errors",
    "UnknownMaterial": ".errors",
    "UnreachableTarget": ".errors",
    "UnsupportedFingerStructure": ".errors",
    "PROTOTYPE": ".model.generator",
    "HandParameters": ".model.generator",
    "hand_urdf": ".model.generator",
    "write_hand_urdf": ".model.generator",
    "Grasp": ".model.grasp",
    "beta": ".model.grasp",
    "Finger": ".model.hand",
    "Hand": ".model.hand",
    "load_hand": ".model.hand",
    "Cube": ".model.objects",
    "Displacement": ".model.objects",
    "Sphere": ".model.objects",
    "Calibration": ".planning.calibration",
    "calibrate_friction": ".planning.calibration",
    "ContinuationDomain": ".planning.continuation",
    "continuation_domain": ".planning.continuation",
    "Theta1Domain": ".planning.domain",
    "analytic_domain": ".planning.domain",
    "AnalyticPremise": ".planning.domain",
    "analytic_premise": ".planning.domain",
    "Plan": ".planning.planner",
    "PlanStep": ".planning.planner",
    "plan": ".planning.planner",
    "initial_grasp": ".planning.start",
    "SynthesisReport": ".planning.synthesis",
    "SynthesisWeights": ".planning.synthesis",
    "synthesize_grasp": ".planning.synthesis",
    "ClosedFormBatch": ".solvers.closed_form",
    "ClosedFormResult": ".solvers.closed_form",
    "FingerSolution": ".solvers.closed_form",
    "closed_form": ".solvers.closed_form",
    "closed_form_batch": ".solvers.closed_form",
    "cross_validate": ".solvers.crossval",
}

__version__ = "0.1.0"

__all__ = [
    "WrenchEquilibrium",
    "wrench_equilibrium",
    "PROTOTYPE",
    "Calibration",
    "ContinuationDomain",
    "ClosedFormBatch",
    "ClosedFormResult",
    "AnalyticPremise",
    "Cube",
    "Displacement",
    "Finger",
    "FingerSolution",
    "FrameNotFound",
    "Grasp",
    "GraspEquilibrium",
    "GraspNotFound",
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
    "SynthesisReport",
    "SynthesisWeights",
    "Sphere",
    "Theta1Domain",
    "UnknownMaterial",
    "UnreachableTarget",
    "UnsupportedFingerStructure",
    "analytic_domain",
    "analytic_premise",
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
    "synthesize_grasp",
    "write_hand_urdf",
]


def __getattr__(name: str) -> object:
    """A public name, imported from its module on first access and then kept here."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'graspopt' has no attribute {name!r}")
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
