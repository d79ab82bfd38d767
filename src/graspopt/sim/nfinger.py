"""A joint swept until the object drops, for hands of three or more fingers.

The n-finger analogue of :func:`graspopt.sim.experiments.theta1_drop` (Table II): a grasp is
squeezed and settled as in :mod:`graspopt.sim.run`, and then one joint turns at ``rate`` until
the object drops or the joint reaches its limit. With gravity on, "drops" means its centre fell
10 mm below where it settled; with gravity off (``gravity=False``, the no-load case) that it
moved 10 mm from there in any direction (the squeeze pushed it out). Every recorded step keeps
the commanded configuration, the configuration MuJoCo's joints actually reached, and each pad's
measured normal force (averaged over the 0.5° since the previous record), so that a model can
be evaluated on the same sweep.

- :func:`joint_drop`: a generated hand (:class:`~graspopt.model.generator.HandParameters`)
  holding the 70 mm sphere in its ring start (:func:`graspopt.planning.ring.ring_grasp`:
  every fingertip on the sphere, distal links parallel to the palm axis).
- :func:`urdf_joint_drop`: a hand loaded from its URDF (the Allegro,
  :mod:`graspopt.sim.urdf_hand`) in a grasp the caller gives (``q`` with every grasping
  contact on the object).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput
from ..model.generator import HandParameters
from ..model.hand import Hand, load_hand
from ..model.objects import GraspedObject, Sphere
from ..planning.ring import ring_grasp
from .model import SimModel, SimSettings, build_model
from .run import Simulation, squeeze_depths, squeezed

__all__ = ["TOUCH_FORCE", "JointSweep", "joint_drop", "model_loss", "urdf_joint_drop"]

#: Sweep rate [rad/s]: 10°/s, as the paper's experiments (graspopt.sim.experiments).
DEFAULT_RATE = math.radians(10.0)
#: Steps recorded per degree of the sweep (the rest are simulated, not recorded).
_RECORD_PER_RAD = 1.0 / math.radians(0.5)


@dataclass(frozen=True)
class JointSweep:
    """One sweep.

    Attributes:
        params: The hand's parameters (None for a URDF hand).
        material: Fingertip material.
        finger: The finger whose joint turns.
        joint: Index of that joint within the finger (0 = its first joint).
        direction: +1 or −1.
        dropped: Whether the object dropped before the joint's limit.
        angle: The joint's change at the drop, or the largest reached [rad] (commanded).
        settle_dropped: The object dropped while settling.
        q: Commanded configurations recorded along the sweep ``(K, nq)`` [rad].
        changes: The joint's commanded change at each recorded step ``(K,)`` [rad].
        pad_force: Measured pad normal force of each finger at each recorded step ``(K, n)``
            [N], fingers in the hand's order, the mean over every timestep since the previous
            record (50 ms at 10°/s; the first record: the settled force), 0 where a pad did not
            touch the object over that time (a pad that chatters, off for a few ms, is not
            counted as lost: one sample would be, seen on the generated hand's θ1 sweep).
        com: The object's centre when it settled, world frame [m].
        q_measured: The joint values MuJoCo reached at each recorded step ``(K, nq)`` [rad].
        com_path: The object's centre at each recorded step ``(K, 3)`` [m].
        gravity: Whether gravity was on.
    """

    params: HandParameters | None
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
    q_measured: np.ndarray
    com_path: np.ndarray
    gravity: bool = True


def _check_sweep(hand: Hand, finger: str, joint: int, direction: int, rate: float) -> int:
    """The index into q of the swept joint (arguments checked)."""
    if direction not in (1, -1):
        raise InvalidInput(f"direction: expected +1 or -1, got {direction!r}")
    if not (math.isfinite(rate) and rate > 0):
        raise InvalidInput(f"rate: expected a finite value > 0 rad/s, got {rate!r}")
    f = hand.finger(finger)
    if isinstance(joint, bool) or not isinstance(joint, int) or not 0 <= joint < len(f.q_indices):
        raise InvalidInput(f"joint: expected 0..{len(f.q_indices) - 1} for finger {finger!r}, got {joint!r}")
    return f.q_indices[joint]


def _sweep(
    hand: Hand,
    sim: SimModel,
    q_place: np.ndarray,
    q_start: np.ndarray,
    *,
    finger: str,
    joint: int,
    direction: int,
    rate: float,
    gravity: bool,
    params: HandParameters | None,
) -> JointSweep:
    """Place at ``q_place``, squeeze to ``q_start``, settle, then turn the joint (module docstring)."""
    run = Simulation(sim, q_place, criterion="fall" if gravity else "escape")
    run.grasp(q_start, gravity=gravity)
    i = hand.finger(finger).q_indices[joint]
    limit = (hand.upper[i] if direction > 0 else hand.lower[i]) - q_start[i]
    qs, reached, changes, forces, coms = [], [], [], [], []
    window = np.zeros(len(hand.fingers))  # pad forces summed since the last record
    count = [0]

    def pad_forces() -> np.ndarray:
        pads = run.pad_contacts()
        return np.array([pads.get(g.name, (0.0, 0.0))[0] for g in hand.fingers])

    def record(change: float, q: np.ndarray) -> None:
        qs.append(q.copy())
        reached.append(run.q)
        changes.append(change)
        forces.append(window / count[0] if count[0] else pad_forces())
        window[:] = 0.0
        count[0] = 0
        coms.append(run.com)

    def result(dropped: bool, change: float, settle: bool, com: np.ndarray) -> JointSweep:
        return JointSweep(
            params,
            sim.material,
            finger,
            joint,
            direction,
            dropped,
            change,
            settle,
            np.array(qs).reshape(-1, hand.nq),
            np.array(changes),
            np.array(forces).reshape(-1, len(hand.fingers)),
            com,
            np.array(reached).reshape(-1, hand.nq),
            np.array(coms).reshape(-1, 3),
            gravity,
        )

    if run.dropped:
        return result(True, 0.0, True, sim.obj.com)
    com = run.com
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
            return result(True, change, False, com)
        window += pad_forces()
        count[0] += 1
        if k % every == 0:
            record(change, q)
    return result(False, change, False, com)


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
    gravity: bool = True,
) -> tuple[Hand, JointSweep]:
    """Sweep one joint of a generated hand until the sphere drops (module docstring).

    Returns:
        The planner's hand (built from ``params``) and the :class:`JointSweep`.

    Raises:
        InvalidInput: a bad direction, rate or joint index.
        FrameNotFound: an unknown finger.
    """
    hand = load_hand(params)
    _check_sweep(hand, finger, joint, direction, rate)
    grasp = ring_grasp(hand, Sphere(), height=height)
    sim = build_model(grasp.obj, material, params=params, settings=settings)
    q_start = squeezed(hand, grasp.q, squeeze_depths(sim, hand, grasp.q, grasp.fingers))
    sweep = _sweep(
        hand,
        sim,
        grasp.q,
        q_start,
        finger=finger,
        joint=joint,
        direction=direction,
        rate=rate,
        gravity=gravity,
        params=params,
    )
    return hand, sweep


def urdf_joint_drop(
    hand: Hand,
    q: object,
    obj: GraspedObject,
    material: str,
    fingers: tuple[str, ...],
    *,
    finger: str,
    joint: int,
    direction: int = 1,
    rate: float = DEFAULT_RATE,
    settings: SimSettings | None = None,
    gravity: bool = True,
) -> JointSweep:
    """Sweep one joint of a URDF hand (the Allegro) holding ``obj`` at ``q`` until it drops.

    Args:
        hand: A hand loaded from its URDF file (:func:`graspopt.sim.urdf_hand.build_hand_model`).
        q: The grasp [rad]: every finger of ``fingers`` touching ``obj`` with its pad
            (:mod:`graspopt.sim.urdf_hand`: the pad's surface passes through the contact point).
        obj: The object at its grasped position (``obj.com``, world frame [m]).
        material: Fingertip material.
        fingers: The grasping fingers (each is squeezed into the object by the Hertz penetration
            plus its servos' deflection at the grip force, :func:`graspopt.sim.run.squeeze_depths`).
        finger: The finger whose joint turns.
        joint: Index of that joint within the finger.
        direction: +1 or −1.
        rate: Sweep rate [rad/s].
        settings: Simulation settings (default: :class:`~graspopt.sim.model.SimSettings`).
        gravity: Gravity on (drop = a 10 mm fall) or off (drop = a 10 mm escape).

    Raises:
        InvalidInput: a bad direction, rate, joint index or hand (``build_hand_model``).
        FrameNotFound: an unknown finger.
        UnreachableTarget: a squeeze the finger cannot reach.
    """
    from .urdf_hand import build_hand_model, squeezed_contacts

    qq = hand.check_q(q)
    _check_sweep(hand, finger, joint, direction, rate)
    sim = build_hand_model(hand, obj, material, settings=settings)
    q_start = squeezed_contacts(hand, qq, squeeze_depths(sim, hand, qq, fingers))
    return _sweep(
        hand,
        sim,
        qq,
        q_start,
        finger=finger,
        joint=joint,
        direction=direction,
        rate=rate,
        gravity=gravity,
        params=None,
    )


#: A pad that MuJoCo measures below this force has lost the object [N] (1 % of the 2.18 N grip).
TOUCH_FORCE = 0.02


def model_loss(
    hand: Hand,
    sweep: JointSweep,
    friction_coefficient: float,
    clearance_radius: float,
    mass: float,
    *,
    measured: bool = False,
    touch: float = TOUCH_FORCE,
    tolerance: float = 1e-3,
) -> float | None:
    """Where the n-finger model first fails along a MuJoCo sweep: the joint change [rad], or None.

    None: the model (:func:`graspopt.contact.wrench.wrench_equilibrium`) holds at every
    recorded step.

    At each recorded step the model takes the fingers whose pads MuJoCo measures pressing
    (above ``touch`` [N]: the model itself assumes every fingertip it is given touches, so a
    pad swung off the object would still "hold"), at the commanded configuration, or at the
    one MuJoCo's joints reached (``measured``). A sweep run without gravity is checked without
    a load (the paper's scale-free squeeze); one with gravity against the object's weight
    ``mass`` [kg] at its centre (the settled one; with ``measured``, the one recorded at that
    step), each pad pressing at most with the mean force MuJoCo measured on the touching pads.
    Fewer than two touching pads fail.
    """
    from ..contact.fingertips import contact_frames
    from ..contact.wrench import gravity_wrench, wrench_equilibrium

    names = [f.name for f in hand.fingers]
    configs = sweep.q_measured if measured else sweep.q
    for k, (q, force) in enumerate(zip(configs, sweep.pad_force, strict=True)):
        touching = tuple(f for f, v in zip(names, force, strict=True) if v > touch)
        if len(touching) < 2:
            return float(sweep.changes[k])
        fr = contact_frames(hand, q, touching)
        frames = [fr[f] for f in touching]
        if sweep.gravity:
            com = sweep.com_path[k] if measured else sweep.com
            grip = float(np.mean(force[force > touch]))
            weight = gravity_wrench(mass, com)
            res = wrench_equilibrium(
                frames, friction_coefficient, clearance_radius, weight, grip_force=grip, tolerance=tolerance
            )
        else:
            res = wrench_equilibrium(frames, friction_coefficient, clearance_radius, tolerance=tolerance)
        if not bool(res.holds):
            return float(sweep.changes[k])
    return None
