"""The paper's two drop experiments (sec. IV-B), run in MuJoCo.

Both start from the paper's start (:func:`graspopt.planning.start.initial_grasp`: the 70 mm sphere
between parallel, vertical distal phalanges), squeezed and settled as in
:mod:`graspopt.sim.run`, and report the angle at which the object **dropped** — its centre
fell ``drop_distance`` (10 mm) below where it settled (or, without gravity, left its place
by that much). At the sweep rates used (10°/s) a 10 mm fall lags the loss of grip by
≈ 45 ms, i.e. ≈ 0.5° of θ1 or φ.

**θ1 until the object drops** (Table II: "we actuate the base DC motor to change θ1; once
the object drops, we count that position as the limit"), :func:`theta1_drop`: only θ1 of
the finger turns, as the paper did; every other joint holds its squeezed start. The pad then
swings on a circle about the yaw axis, so the distance between the pads grows
(``≈ ρ (1 − cos δ)`` for a pad axis ρ from the yaw axis, with a sideways part the round pad
slides over) and the squeeze — the grip — is lost with it.

A trial is perturbed (seeded): the object's start by N(0, σ_x²) per axis, every joint's
command by N(0, σ_q²) — the "mechanical errors" the paper names.

**φ until the object drops** (Fig. 9: "continue actuating the distal phalanx DC motors to
increase the intersection angle φ"), :func:`phi_drop`: φ widened in steps, each finger's
distal link tilted by ψ = φ/2 towards the other (ω = π/2 − ψ: closing), each pad commanded
tangent to the sphere (its settled centre) with the same squeeze, and *rolled*: a straight
pad that tilts on a sphere without slipping touches it ``R ψ`` higher along the pad than at
the start, so the pad's contact point (the URDF contact frame) is put ``R ψ`` below the
tangency. The object then need not move while friction holds — only the pad normal tilts,
which is Fig. 7's model — and the pad is lengthened upwards (``pad_above`` 30 mm) to carry
the rolled contact. (Keeping the contact frame at the tangency instead drags the sphere up
the pads by friction; turning the distal joints alone — their pivot lies L4 = 30 mm below
the contact — drives the pads ``≈ L4 sin ψ`` into the sphere, past Hertz's range (a → R)
within a few degrees: a thick silicone pad absorbs that, a point contact cannot. Neither
is run.) φ is measured as the angle between the two distal links in MuJoCo.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import GraspoptError, InvalidInput
from ..model.hand import Hand, load_hand
from ..model.objects import Sphere
from ..planning.start import initial_grasp
from ..solvers.closed_form import closed_form
from .model import SimSettings, build_model, hand_parameters
from .run import DEFAULT_DROP_DISTANCE, Simulation, squeeze_depths, squeezed

__all__ = [
    "DEFAULT_JOINT_STD",
    "DEFAULT_OBJECT_STD",
    "DEFAULT_SWEEP_RATE",
    "PhiTrial",
    "Theta1Trial",
    "phi_drop",
    "theta1_drop",
]

#: Sweep rate of θ1 and φ [rad/s]: 10°/s, slow against the grasp's dynamics (servo ≈ 50 Hz,
#: contact τ ≤ 0.1 s) and near a geared DC motor's speed under position control.
DEFAULT_SWEEP_RATE = math.radians(10.0)
#: Perturbation of a trial's start: σ of the object's position per axis [m] and of every
#: joint's command [rad] (our choice: the placement and backlash of a hand-built prototype).
DEFAULT_OBJECT_STD = 0.0005
DEFAULT_JOINT_STD = math.radians(0.25)
#: Time held after a sweep reaches its end, to see a late drop [s].
_END_HOLD = 1.0
#: Pad length above the contact point in the φ experiment [m]: the rolled contact climbs
#: R ψ ≈ 35 mm × 0.6 = 21 mm up the pad by ψ = 35° (φ = 70°, past 2λ of every material).
_PHI_PAD_ABOVE = 0.030
#: Escape from its place that counts as losing the object without gravity [m].
_ESCAPE_DISTANCE = 0.001


@dataclass(frozen=True)
class Theta1Trial:
    """One θ1 sweep.

    Attributes:
        material: Fingertip material.
        finger: The finger whose θ1 turns.
        direction: +1 or −1 (sign of the θ1 change).
        seed: Seed of the perturbation (None: unperturbed).
        dropped: Whether the object dropped before the sweep's end (the joint limit).
        angle: Measured θ1 change at the drop [rad] (signed), or the largest reached.
        settle_dropped: The object dropped while settling, before θ1 moved.
        grip_force: Mean measured pad normal force after settling [N].
        history: Every 0.5° of the sweep: (θ1 change [rad], normal force on the turning
            finger's pad [N], on the other pads (mean) [N]), up to the drop.
    """

    material: str
    finger: str
    direction: int
    seed: int | None
    dropped: bool
    angle: float
    settle_dropped: bool
    grip_force: float
    history: tuple[tuple[float, float, float], ...] = ()


@dataclass(frozen=True)
class PhiTrial:
    """One φ sweep.

    Attributes:
        material: Fingertip material.
        gravity: Whether gravity was on.
        dropped: Whether the object dropped before the sweep's end.
        phi_commanded: Commanded φ at the drop (or the last step) [rad].
        phi_measured: Measured angle between the distal links then [rad].
        reason: Why the sweep ended without a drop ("" when it dropped).
        grip_force: Mean measured pad normal force after settling [N].
        history: Per step: (measured φ [rad], mean pad normal force [N], displacement of
            the object from its settled place [m]), up to the drop.
    """

    material: str
    gravity: bool
    dropped: bool
    phi_commanded: float
    phi_measured: float
    reason: str
    grip_force: float
    history: tuple[tuple[float, float, float], ...] = ()

    def force_while_held(self, slip: float = 0.001) -> float:
        """Mean pad normal force at the last step the object had moved less than ``slip`` [N]."""
        held = [f for _, f, moved in self.history if moved < slip]
        return held[-1] if held else self.grip_force


def _positive(name: str, value: float, unit: str) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0):
        raise InvalidInput(f"{name}: expected a finite value > 0 {unit}, got {value!r}")
    return v


def _start(
    material: str,
    hand: Hand,
    settings: SimSettings | None,
    seed: int | None,
    object_std: float,
    joint_std: float,
    gravity: bool = True,
    criterion: str = "fall",
):  # noqa: ANN202
    params = hand_parameters(hand)  # the given hand, not the prototype (issue 13)
    grasp = initial_grasp(hand, Sphere())
    sim = build_model(grasp.obj, material, params, settings=settings)
    depths = squeeze_depths(sim, hand, grasp.q, grasp.fingers)
    q_start = squeezed(hand, grasp.q, depths)
    offset = np.zeros(3)
    if seed is not None:
        rng = np.random.default_rng(seed)
        offset = rng.normal(0.0, object_std, 3)
        q_start = q_start + rng.normal(0.0, joint_std, len(q_start))
    run = Simulation(sim, grasp.q, object_offset=offset, criterion=criterion)
    run.grasp(q_start, gravity=gravity)
    forces = run.pad_contacts()
    grip = float(np.mean([forces.get(f, (0.0, 0.0))[0] for f in grasp.fingers]))
    return grasp, sim, depths, q_start, run, grip


def theta1_drop(
    material: str,
    direction: int,
    *,
    finger: str = "A",
    seed: int | None = None,
    rate: float = DEFAULT_SWEEP_RATE,
    object_std: float = DEFAULT_OBJECT_STD,
    joint_std: float = DEFAULT_JOINT_STD,
    hand: Hand | None = None,
    settings: SimSettings | None = None,
) -> Theta1Trial:
    """Turn θ1 of ``finger`` until the sphere drops or θ1 reaches its limit (module docstring).

    Args:
        material: Fingertip material name.
        direction: +1 or −1.
        finger: The finger whose θ1 turns.
        seed: Seed of the start's perturbation; None: unperturbed.
        rate: Sweep rate [rad/s].
        object_std: σ of the object's start position per axis [m].
        joint_std: σ of every joint command's offset [rad].
        hand: The planner's hand (default: the prototype).
        settings: Simulation settings.

    Returns:
        The :class:`Theta1Trial`.

    Raises:
        InvalidInput: a bad direction or rate.
        FrameNotFound: an unknown finger.
    """
    if direction not in (1, -1):
        raise InvalidInput(f"direction: expected +1 or -1, got {direction!r}")
    rate = _positive("rate", rate, "rad/s")
    h = load_hand() if hand is None else hand
    f = h.finger(finger)
    grasp, sim, depths, q_start, run, grip = _start(material, h, settings, seed, object_std, joint_std)
    i1 = f.q_indices[0]
    lo, hi = h.lower[i1], h.upper[i1]
    limit = (hi if direction > 0 else lo) - q_start[i1]
    adr = sim.qpos_adr[i1]
    theta0 = float(run.data.qpos[adr])
    if run.dropped:
        return Theta1Trial(material, f.name, direction, seed, True, 0.0, True, grip)
    dt = sim.model.opt.timestep
    q = q_start.copy()
    n_sweep = math.ceil(abs(limit) / (rate * dt))
    every = max(1, round(math.radians(0.5) / (rate * dt)))
    history: list[tuple[float, float, float]] = []
    others = [g for g in grasp.fingers if g != f.name]

    def record() -> None:
        forces = run.pad_contacts()
        rest = float(np.mean([forces.get(g, (0.0, 0.0))[0] for g in others])) if others else 0.0
        history.append((float(run.data.qpos[adr]) - theta0, forces.get(f.name, (0.0, 0.0))[0], rest))

    for k in range(1, n_sweep + 1):
        q[i1] = q_start[i1] + direction * min(rate * k * dt, abs(limit))
        run.step(q.copy())
        if run.dropped:
            angle = float(run.data.qpos[adr]) - theta0
            return Theta1Trial(material, f.name, direction, seed, True, angle, False, grip, tuple(history))
        if k % every == 0:
            record()
    run.hold(_END_HOLD)
    angle = float(run.data.qpos[adr]) - theta0
    return Theta1Trial(material, f.name, direction, seed, run.dropped, angle, False, grip, tuple(history))


def _distal_angle_between(run: Simulation, sim) -> float:  # noqa: ANN001
    m, d = sim.model, run.data
    axes = [d.xmat[m.body(f"{f}_link4").id].reshape(3, 3)[:, 2] for f in sim.fingers[:2]]
    return math.acos(max(-1.0, min(1.0, float(axes[0] @ axes[1]))))


def phi_drop(
    material: str,
    *,
    gravity: bool = True,
    step: float = math.radians(1.0),
    rate: float = DEFAULT_SWEEP_RATE,
    max_phi: float = math.radians(140.0),
    hand: Hand | None = None,
    settings: SimSettings | None = None,
    drop_distance: float | None = None,
    split: tuple[float, float] = (0.5, 0.5),
) -> PhiTrial:
    """Widen φ step by step until the sphere drops (module docstring).

    Args:
        material: Fingertip material name.
        gravity: Gravity on (the experiment) or off (the equilibrium of Fig. 7's model).
        step: φ increment per step [rad]; each step takes ``step / rate``.
        rate: Mean sweep rate [rad/s].
        max_phi: Largest φ tried [rad] (Fig. 7 and 9 go to 140°).
        hand: The planner's hand (default: the prototype).
        settings: Simulation settings (default: :class:`SimSettings` with ``pad_above``
            30 mm).
        drop_distance: Fall (with gravity) or escape (without) that counts as a drop [m];
            None: 10 mm fall, or 1 mm escape (without gravity nothing pulls a squeezed-out
            object away: it creeps out of the pads, and is lost once it has left its place).
        split: The share of φ each grasping finger's pad tilts by, in the grasp's finger
            order: (½, ½) the paper's symmetric bend; (1, 0) the asymmetric one (the first
            finger alone tilts by φ, the other holds).

    Returns:
        The :class:`PhiTrial`.

    Raises:
        InvalidInput: a bad step, rate or max_phi.
    """
    step = _positive("step", step, "rad")
    rate = _positive("rate", rate, "rad/s")
    max_phi = _positive("max_phi", max_phi, "rad")
    if len(split) != 2 or not all(math.isfinite(v) and 0 <= v <= 1 for v in split) or abs(sum(split) - 1) > 1e-12:
        raise InvalidInput(f"split: expected two shares in [0, 1] summing to 1, got {split!r}")
    h = load_hand() if hand is None else hand
    s = SimSettings(pad_above=_PHI_PAD_ABOVE) if settings is None else settings
    grasp, sim, depths, q_start, run, grip = _start(
        material, h, s, None, 0.0, 0.0, gravity=gravity, criterion="fall" if gravity else "escape"
    )
    if drop_distance is None:
        drop_distance = DEFAULT_DROP_DISTANCE if gravity else _ESCAPE_DISTANCE
    run.drop_distance = _positive("drop_distance", drop_distance, "m")
    if run.dropped:
        return PhiTrial(material, gravity, True, 0.0, _distal_angle_between(run, sim), "", grip)
    centre = run.com
    radius = grasp.obj.half_width
    q = q_start.copy()
    n_steps = math.ceil(max_phi / step - 1e-9)
    step_time = step / rate
    phi = 0.0
    history: list[tuple[float, float, float]] = []

    def record() -> None:
        contacts = run.pad_contacts()
        force = float(np.mean([contacts.get(f, (0.0, 0.0))[0] for f in grasp.fingers]))
        history.append((_distal_angle_between(run, sim), force, float(np.linalg.norm(run.com - centre))))

    for k in range(1, n_steps + 1):
        phi = min(k * step, max_phi)
        target_q = q.copy()
        try:
            for f, share in zip(grasp.fingers, split, strict=False):
                psi = share * phi
                omega = math.pi / 2 - psi
                e_x, _, e_z = h.finger_axes(f, q_start)
                n = math.sin(omega) * e_x - math.cos(omega) * e_z  # pad normal, tilted down by ψ
                d = math.cos(omega) * e_x + math.sin(omega) * e_z  # distal direction
                rolled = radius - depths[f]  # the pad's line, at that distance from the centre
                target = centre - rolled * n - rolled * psi * d
                target_q = closed_form(h, f, target, omega, q_near=target_q).solution.apply(h, target_q)
        except GraspoptError as exc:
            return PhiTrial(
                material,
                gravity,
                False,
                phi - step,
                _distal_angle_between(run, sim),
                f"the hand cannot go on: {exc}",
                grip,
                tuple(history),
            )
        run.follow(target_q[None, :], step_time)
        q = target_q
        if run.dropped:
            return PhiTrial(material, gravity, True, phi, _distal_angle_between(run, sim), "", grip, tuple(history))
        record()
    run.hold(_END_HOLD)
    return PhiTrial(
        material,
        gravity,
        run.dropped,
        phi,
        _distal_angle_between(run, sim),
        "" if run.dropped else "reached max_phi",
        grip,
        tuple(history),
    )
