"""Physics check of the plans: the prototype hand in MuJoCo (the optional extra ``sim``).

The paper validated its plans on a real hand (sec. IV-B); MuJoCo plays that role here, as
independent physics: its object body's pose is the measurement, never our kinematics.

    contact      fingertip material (E, ν, μ) -> MuJoCo solref / solimp / friction, condim 6
    model        the hand's URDF (graspopt.model.generator) -> MjSpec: servos, capsule pads, object
    clearance_pad  the paper's fingertip: a pad on a joint with clearance r (SimSettings.pad)
    run          execute a plan (squeeze, settle, follow, hold) and measure the object
    experiments  the paper's drop experiments: θ1 (Table II) and φ (Fig. 9)
    perturb      seeded trial perturbations: servo error, μ scatter, COM offset (Table III)
    stamp        Fig. 11's stamping test: the contact's track on the pad, patch area
    agreement    the 16-line test against MuJoCo on seeded random tangent grasps
    render       pictures: MuJoCo's offscreen renderer, or a matplotlib drawing

``contact`` needs only numpy; everything else needs ``mujoco`` (``pip install
'graspopt[sim]'``) and raises :class:`graspopt.errors.MissingDependency` without it.
"""

from .contact import MujocoContact, contact_parameters

__all__ = [
    "MujocoContact",
    "PhiTrial",
    "SimModel",
    "SimResult",
    "SimSettings",
    "Simulation",
    "Theta1Trial",
    "build_model",
    "contact_parameters",
    "phi_drop",
    "simulate_plan",
    "simulate_task",
    "simulate_tasks",
    "theta1_drop",
]

_LAZY = {
    "SimModel": "model",
    "SimSettings": "model",
    "build_model": "model",
    "SimResult": "run",
    "Simulation": "run",
    "simulate_plan": "run",
    "simulate_task": "run",
    "simulate_tasks": "run",
    "PhiTrial": "experiments",
    "Theta1Trial": "experiments",
    "phi_drop": "experiments",
    "theta1_drop": "experiments",
}


def __getattr__(name: str) -> object:
    """Import the MuJoCo-backed parts on first use (so ``contact`` works without MuJoCo)."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'graspopt.sim' has no attribute {name!r}")
    from importlib import import_module

    return getattr(import_module(f".{module}", __name__), name)
