"""A joint swept until the sphere drops, for generated hands of three or more fingers.

The n-finger analogue of :func:`graspopt.sim.experiments.theta1_drop` (Table II): the hand of
:class:`~graspopt.model.generator.HandParameters` holds the 70 mm sphere in its ring start
(:func:`graspopt.planning.ring.ring_grasp`: every fingertip on the sphere, distal links parallel
to the palm axis), squeezed and settled as in :mod:`graspopt.sim.run` (gravity on), and then one
joint turns at ``rate`` until the sphere drops (its centre 10 mm below where it settled) or the
joint reaches its limit. Every step records the commanded configuration and the mean pad force
MuJoCo measures, so that a model can be evaluated on the same sweep.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..model.generator import HandParameters
from ..model.hand import Hand, load_hand
from ..model.objects import Sphere
from ..planning.ring import ring_grasp
from .model import SimSettings, build_model
from .run import Simulation, squeeze_depths, squeezed

__all__ = ["JointSweep", "joint_drop"]

#: Sweep rate [rad/s]: 10°/s, as the paper's experiments (graspopt.sim.experiments).
DEFAULT_RATE = math.radians(10.0)
#: Steps recorded per degree of the sweep (the rest are simulated, not recorded).
_RECORD_PER_RAD = 1.0 / math.radians(0.5)


@dataclass(frozen=True)
class JointSweep:
    """One sweep.

    Attributes:
        params: The hand's parameters.
        material: Fingertip material.
        finger: The finger whose joint turns.
        joint: Index of that joint within the finger (0 = θ1).
        direction: +1 or −1.
        dropped: Whether the sphere dropped before the joint's limit.
        angle: The joint's change at the drop, or the largest reached [rad] (commanded).
        settle_dropped: The sphere dropped while settling.
        q: Commanded configurations recorded along the sweep ``(K, nq)`` [rad].
        changes: The joint's commanded change at each recorded step ``(K,)`` [rad].
        pad_force: Measured pad normal force of each finger at each recorded step ``(K, n)``
            [N], fingers in the hand's order (0 where a pad does not touch the sphere).
        com: The sphere's centre when it settled, world frame [m].
    """

    params: HandParameters
    material: str
    finger: str
    joint: int
    direction: int
    dropped: bool
    angle: float
    settle_dropped: bool
    q: np.ndarray
    changes: np.ndarray
    pad_force: np.ndarray
    com: np.ndarray


def joint_drop(
    params: HandParameters,
    material: str,
    *,
    finger: str = "A",
    joint: int = 0,
    direction: int = 1,
    height: float = 0.10,
    rate: float = DEFAULT_RATE,
    settings: SimSettings | None = None,
) -> tuple[Hand, JointSweep]:
    """Sweep one joint of a generated hand until the sphere drops (module docstring).

    Returns:
        The planner's hand (built from ``params``) and the :class:`JointSweep`.

    Raises:
        InvalidInput: a bad direction, rate or joint index.
        FrameNotFound: an unknown finger.
    """
    if direction not in (1, -1):
        raise InvalidInput(f"direction: expected +1 or -1, got {direction!r}")
    if not (math.isfinite(rate) and rate > 0):
        raise InvalidInput(f"rate: expected a finite value > 0 rad/s, got {rate!r}")
    hand = load_hand(params)
    f = hand.finger(finger)
    if not 0 <= joint < len(f.q_indices):
        raise InvalidInput(f"joint: expected 0..{len(f.q_indices) - 1} for finger {finger!r}, got {joint!r}")
    grasp = ring_grasp(hand, Sphere(), height=height)
    sim = build_model(grasp.obj, material, params=params, settings=settings)
    q_start = squeezed(hand, grasp.q, squeeze_depths(sim, hand, grasp.q, grasp.fingers))
    run = Simulation(sim, grasp.q, criterion="fall")
    run.grasp(q_start, gravity=True)
    i = f.q_indices[joint]
    limit = (hand.upper[i] if direction > 0 else hand.lower[i]) - q_start[i]
    qs, changes, forces = [], [], []

    def record(change: float, q: np.ndarray) -> None:
        pads = run.pad_contacts()
        qs.append(q.copy())
        changes.append(change)
        forces.append([pads.get(g.name, (0.0, 0.0))[0] for g in hand.fingers])

    def result(dropped: bool, change: float, settle: bool) -> tuple[Hand, JointSweep]:
        return hand, JointSweep(
            params,
            material,
            f.name,
            joint,
            direction,
            dropped,
            change,
            settle,
            np.array(qs).reshape(-1, hand.nq),
            np.array(changes),
            np.array(forces).reshape(-1, len(hand.fingers)),
            run.com if not settle else grasp.obj.com,
        )

    com = run.com
    if run.dropped:
        return result(True, 0.0, True)
    record(0.0, q_start)
    dt = sim.model.opt.timestep
    n = math.ceil(abs(limit) / (rate * dt))
    every = max(1, round(1.0 / (_RECORD_PER_RAD * rate * dt)))
    q = q_start.copy()
    change = 0.0
    for k in range(1, n + 1):
        change = direction * min(rate * k * dt, abs(limit))
        q[i] = q_start[i] + change
        run.step(q.copy())
        if run.dropped:
            out = result(True, change, False)
            return out[0], _with_com(out[1], com)
        if k % every == 0:
            record(change, q)
    out = result(False, change, False)
    return out[0], _with_com(out[1], com)


def _with_com(sweep: JointSweep, com: np.ndarray) -> JointSweep:
    from dataclasses import replace

    return replace(sweep, com=com)
