"""Seeded perturbations of a simulated trial: servo error, friction scatter, COM offset.

The paper repeats each experiment (Table II: 5 trials; Table III: 5 trials of the sphere)
and blames its scatter on "the uncertainty of the mini DC motors" and "mechanical errors".
A :class:`Perturbation` draws, from one seed:

- **servo error**: a constant offset of every joint command, N(0, σ_q²) (a position servo's
  calibration / backlash error; it stays through the trial);
- **μ scatter**: the pad–object friction (sliding, torsional and rolling, which all scale
  with μ: :mod:`graspopt.sim.contact`) times ``1 + u``, u ~ U(−s, s) per pad;
- **COM offset**: the object's centre of mass moved from its geometric centre by U(−c, c)
  per axis (the planner assumes it at the centre; a printed part's infill is not uniform).

:func:`apply` edits the compiled MuJoCo model in place (``pair_friction``, ``body_ipos``): a
model perturbed once is used for one trial only. The object's measured pose stays that of
its geometric centre (its free joint's frame).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from ..errors import InvalidInput
from ..model.hand import Hand
from .model import SimModel
from .run import SimResult

__all__ = [
    "DEFAULT_COM_RANGE",
    "DEFAULT_MU_SCATTER",
    "DEFAULT_SERVO_STD",
    "Perturbation",
    "apply",
    "perturbed_task",
]

#: σ of a servo's constant command error [rad]: 0.5°, the backlash of a small geared DC motor
#: (spur gearheads of the size the paper's 8 direct-driven motors need quote 0.5–1.5°; our
#: choice at the low end, since the paper's hand reached ≈ 96 % of its rotations).
DEFAULT_SERVO_STD = math.radians(0.5)
#: Half-range of the relative μ scatter: ±10 % (issue 13 §3).
DEFAULT_MU_SCATTER = 0.10
#: Half-range of the COM offset per axis [m]: ±1 mm (issue 13 §3).
DEFAULT_COM_RANGE = 0.001


@dataclass(frozen=True)
class Perturbation:
    """One trial's perturbation (module docstring).

    Attributes:
        seed: The seed it was drawn from.
        joint_offset: Constant error of every joint command [rad], planner order.
        mu_factor: Finger -> factor on its pad's friction.
        com_offset: Centre of mass from the object's geometric centre, object frame [m].
    """

    seed: int
    joint_offset: np.ndarray
    mu_factor: Mapping[str, float]
    com_offset: np.ndarray

    @classmethod
    def draw(
        cls,
        seed: int,
        sim: SimModel,
        *,
        servo_std: float = DEFAULT_SERVO_STD,
        mu_scatter: float = DEFAULT_MU_SCATTER,
        com_range: float = DEFAULT_COM_RANGE,
    ) -> Perturbation:
        """Draw a perturbation for ``sim``'s hand from ``seed`` (its own generator).

        Raises:
            InvalidInput: a negative or non-finite size, or μ scatter ≥ 1.
        """
        for name, v in (("servo_std", servo_std), ("mu_scatter", mu_scatter), ("com_range", com_range)):
            if not (math.isfinite(v) and v >= 0):
                raise InvalidInput(f"{name}: expected a finite value >= 0, got {v!r}")
        if mu_scatter >= 1:
            raise InvalidInput(f"mu_scatter: expected < 1 (μ stays > 0), got {mu_scatter!r}")
        rng = np.random.default_rng(seed)
        joints = rng.normal(0.0, servo_std, len(sim.joint_names))
        mu = {f: float(1.0 + rng.uniform(-mu_scatter, mu_scatter)) for f in sim.fingers}
        com = rng.uniform(-com_range, com_range, 3)
        return cls(int(seed), joints, MappingProxyType(mu), com)


def apply(sim: SimModel, p: Perturbation) -> None:
    """Put the friction scatter and the COM offset into ``sim``'s compiled model (in place).

    The servo error is a command offset: pass ``p.joint_offset`` to
    :func:`graspopt.sim.run.simulate_plan` (``command_offset``).
    """
    m = sim.model
    for f, factor in p.mu_factor.items():
        pid = m.pair(f"{f}_pad_object").id
        m.pair_friction[pid] = np.asarray(sim.contacts[f].friction, dtype=float) * factor
    m.body_ipos[sim.object_body] = p.com_offset


def perturbed_task(
    task: str,
    obj: str,
    material: str,
    seed: int,
    *,
    hand: Hand | None = None,
    servo_std: float = DEFAULT_SERVO_STD,
    mu_scatter: float = DEFAULT_MU_SCATTER,
    com_range: float = DEFAULT_COM_RANGE,
) -> tuple[SimResult, Perturbation]:
    """Plan one of the paper's tasks and execute it on a model perturbed by ``seed``.

    The plan is the unperturbed one: the planner knows nothing of the errors.

    Returns:
        The :class:`~graspopt.sim.run.SimResult` and the :class:`Perturbation` drawn.

    Raises:
        InvalidInput: an unknown task or object, bad perturbation sizes, a hand the simulation
            cannot build.
    """
    from ..model.hand import load_hand
    from ..planning.tasks import PAPER_OBJECTS, TASKS, run_task
    from .model import build_model, hand_parameters
    from .run import simulate_plan

    if task not in TASKS:
        raise InvalidInput(f"task: expected one of {', '.join(TASKS)}, got {task!r}")
    if obj not in PAPER_OBJECTS:
        raise InvalidInput(f"obj: expected one of {', '.join(PAPER_OBJECTS)}, got {obj!r}")
    h = load_hand() if hand is None else hand
    result = run_task(h, task, obj, material)
    sim = build_model(result.plan.grasp.obj, material, hand_parameters(h))
    p = Perturbation.draw(seed, sim, servo_std=servo_std, mu_scatter=mu_scatter, com_range=com_range)
    apply(sim, p)
    out = simulate_plan(result.plan, h, sim=sim, command_offset=p.joint_offset, task=task, object_name=obj)
    return out, p
