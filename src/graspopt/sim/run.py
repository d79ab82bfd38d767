"""Execute planned joint trajectories in MuJoCo and measure what the object did.

The protocol of one run (:class:`Simulation`):

1. **Place**: the hand at the planned initial grasp ``q0`` (pads touching the object, no
   force), the object's free body at the grasp's centre of mass.
2. **Grasp**: the servos are ramped to the *squeezed* start — each contact target pushed
   ``squeeze depth`` into the object along the pad normal, the distal angle kept (the closed
   form) — with gravity off, as a hand closes on an object held out to it; then gravity is
   switched on and the grasp settles. Position control makes grip force only out of
   position error, so the squeeze is what grips: the depth is the Hertz penetration δ0 at the
   design grip force F0 (:mod:`graspopt.sim.contact`) plus the servo's own deflection under
   F0, ``F0 · nᵀ J K⁻¹ Jᵀ n`` (K = kp·I, J the contact Jacobian of the planner's model), so
   the settled normal force is ≈ F0 (each run measures and reports it).
3. **Move**: the servos follow the plan's joint waypoints, each squeezed the same way,
   linearly interpolated, ``step_time`` per plan step.
4. **Hold** the last waypoint, then measure.

What is measured comes from MuJoCo's object body only (``qpos`` of its free joint): the
translation of its centre of mass and the rotation vector of ``R_end R_start^T`` (world
axes, about the centre of mass), from the settled grasp to the end of the hold. Nothing of
the planner's kinematics is read back as a measurement.

The object **dropped** when its centre of mass fell more than ``drop_distance`` (10 mm)
below where the plan takes it; the time it happened is reported.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np
import pinocchio as pin

from ..errors import InvalidInput
from ..model.hand import Hand, load_hand
from ..model.objects import Displacement, GraspedObject, parse_object
from ..planning.planner import Plan, plan
from ..planning.start import initial_grasp
from ..planning.tasks import PAPER_OBJECTS, TASKS, Task, run_task
from ..solvers.closed_form import closed_form
from ._mujoco import require_mujoco
from .model import SimModel, SimSettings, build_model, hand_parameters

__all__ = [
    "DEFAULT_DROP_DISTANCE",
    "DEFAULT_STEP_TIME",
    "SimResult",
    "Simulation",
    "achieved_percent",
    "rotation_error",
    "servo_compliance",
    "simulate_motion",
    "simulate_plan",
    "simulate_task",
    "simulate_tasks",
    "squeeze_depths",
    "squeezed",
    "text_table",
    "uncommanded",
]

#: Fall below the commanded height that counts as a drop [m]: well above any slip the soft
#: contacts allow (< 1 mm) and well below where a lost object is after 0.1 s (≈ 50 mm).
DEFAULT_DROP_DISTANCE = 0.010
#: Time per plan step [s]: 1 mm or 1° per step (the planner's default) at 10 mm/s, 10°/s.
DEFAULT_STEP_TIME = 0.1
#: Ramp of the squeeze [s] (gravity off) and settling time after it (gravity on) [s].
GRASP_RAMP_TIME = 0.3
SETTLE_TIME = 0.5
#: Hold after the last waypoint before measuring [s].
HOLD_TIME = 0.5


# ----------------------------------------------------------------------------- commands
def servo_compliance(hand: Hand, finger: str, q: np.ndarray, kp: float) -> float:
    """Compliance of a finger's position servos along its pad normal [m/N].

    ``nᵀ J K⁻¹ Jᵀ n`` with ``K = kp·I`` over the finger's joints and J the contact point's
    translational Jacobian (world-aligned) of the planner's model.
    """
    f = hand.finger(finger)
    J = hand.contact_jacobian(f, q)[:, list(f.q_indices)]
    n = hand.pad_normal(f, q)
    v = J.T @ n
    return float(v @ v) / float(kp)


def squeeze_depths(sim: SimModel, hand: Hand, q: np.ndarray, fingers: Sequence[str]) -> dict[str, float]:
    """Squeeze depth per finger [m]: Hertz δ0 at F0 plus the servos' deflection under F0."""
    out = {}
    for f in fingers:
        c = sim.contacts[f]
        out[f] = c.penetration + c.grip_force * servo_compliance(hand, f, q, sim.settings.kp)
    return out


def squeezed(hand: Hand, q: object, depths: Mapping[str, float]) -> np.ndarray:
    """``q`` with each finger's contact pushed ``depths[f]`` [m] along its pad normal.

    The distal angle ω is kept, so the pad moves parallel to itself (closed form, branch
    nearest ``q``).

    Raises:
        UnreachableTarget / OutsideJointLimits: the squeezed contact is out of reach.
    """
    qq = hand.check_q(q)
    out = qq.copy()
    contacts = hand.contact_points(qq)
    for f, depth in depths.items():
        n = hand.pad_normal(f, qq)
        omega = hand.distal_angle(f, qq)
        out = closed_form(hand, f, contacts[f] + depth * n, omega, q_near=out).solution.apply(hand, out)
    return out


def _rotation_vector(mujoco: Any, quat_end: np.ndarray, quat_start: np.ndarray) -> np.ndarray:
    """Rotation vector [rad] of ``R_end R_start^T`` (world axes) from two wxyz quaternions."""
    inv = np.zeros(4)
    mujoco.mju_negQuat(inv, quat_start)
    rel = np.zeros(4)
    mujoco.mju_mulQuat(rel, quat_end, inv)
    if rel[0] < 0.0:
        rel = -rel
    out = np.zeros(3)
    mujoco.mju_quat2Vel(out, rel, 1.0)
    return out


# --------------------------------------------------------------------------- simulation
class Simulation:
    """One running simulation of a :class:`SimModel` (mutable; the results are not).

    Args:
        sim: The model.
        q0: Hand configuration at placement [rad], the planner's joint order.
        object_offset: Offset of the object's start from ``sim.obj.com`` [m] (perturbations).
        drop_distance: Fall below the expected height (``criterion="fall"``), or distance from
            the expected position (``"escape"``, for runs without gravity), that counts as a
            drop [m].
        criterion: ``"fall"`` or ``"escape"``.
    """

    def __init__(
        self,
        sim: SimModel,
        q0: object,
        *,
        object_offset: object = None,
        drop_distance: float = DEFAULT_DROP_DISTANCE,
        criterion: str = "fall",
    ) -> None:
        self.mujoco = require_mujoco()
        if criterion not in ("fall", "escape"):
            raise InvalidInput(f"criterion: expected 'fall' or 'escape', got {criterion!r}")
        self.criterion = criterion
        self.sim = sim
        self.model = sim.model
        self.data = sim.data()
        q = np.asarray(q0, dtype=float)
        if q.shape != (len(sim.joint_names),) or not np.isfinite(q).all():
            raise InvalidInput(f"q0: expected {len(sim.joint_names)} finite joint values [rad], got shape {q.shape}")
        if not (math.isfinite(drop_distance) and drop_distance > 0):
            raise InvalidInput(f"drop_distance: expected a finite value > 0 m, got {drop_distance!r}")
        self.drop_distance = float(drop_distance)
        offset = np.zeros(3) if object_offset is None else np.asarray(object_offset, dtype=float)
        if offset.shape != (3,) or not np.isfinite(offset).all():
            raise InvalidInput(f"object_offset: expected 3 finite values [m], got {object_offset!r}")
        a = sim.object_qpos_adr
        self.data.qpos[sim.qpos_adr] = q
        self.data.qpos[a : a + 3] = sim.obj.com + offset
        self.data.qpos[a + 3 : a + 7] = (1.0, 0.0, 0.0, 0.0)
        self.data.ctrl[sim.actuators] = q
        self.command = q.copy()
        self.expected = sim.obj.com + offset
        self.drop_time: float | None = None
        self.mujoco.mj_forward(self.model, self.data)

    # -------------------------------------------------------------------------- state
    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return float(self.data.time)

    @property
    def com(self) -> np.ndarray:
        """The object's centre of mass, world frame [m] (a copy)."""
        a = self.sim.object_qpos_adr
        return self.data.qpos[a : a + 3].copy()

    @property
    def quat(self) -> np.ndarray:
        """The object's orientation, wxyz quaternion (a copy)."""
        a = self.sim.object_qpos_adr
        return self.data.qpos[a + 3 : a + 7].copy()

    @property
    def q(self) -> np.ndarray:
        """The hand's joint values [rad], the planner's order (a copy)."""
        return self.data.qpos[self.sim.qpos_adr].copy()

    @property
    def dropped(self) -> bool:
        """Whether the object has dropped so far."""
        return self.drop_time is not None

    def pad_contacts(self) -> dict[str, tuple[float, float]]:
        """Finger -> (normal force [N], penetration [m]) of its pad's contact, summed / deepest.

        Fingers whose pad does not touch the object are absent.
        """
        out: dict[str, tuple[float, float]] = {}
        pads = {g: f for f, g in self.sim.pad_geoms.items()}
        f6 = np.zeros(6)
        for i in range(self.data.ncon):
            con = self.data.contact[i]
            finger = pads.get(int(con.geom1), pads.get(int(con.geom2)))
            if finger is None:
                continue
            self.mujoco.mj_contactForce(self.model, self.data, i, f6)
            force, depth = out.get(finger, (0.0, 0.0))
            out[finger] = (force + float(f6[0]), max(depth, -float(con.dist)))
        return out

    def state(self) -> np.ndarray:
        """The full ``qpos`` (hand and object), for pictures (a copy)."""
        return self.data.qpos.copy()

    # ------------------------------------------------------------------------ stepping
    def step(self, ctrl: np.ndarray) -> None:
        """Command the servos to ``ctrl`` [rad] (planner order) and advance one timestep."""
        self.data.ctrl[self.sim.actuators] = ctrl
        self.command = ctrl
        self.mujoco.mj_step(self.model, self.data)
        if self.drop_time is None:
            a = self.sim.object_qpos_adr
            miss = self.expected - self.data.qpos[a : a + 3]
            gone = miss[2] if self.criterion == "fall" else float(np.linalg.norm(miss))
            if gone > self.drop_distance:
                self.drop_time = self.time

    def _gravity(self, on: bool) -> None:
        bit = int(self.mujoco.mjtDisableBit.mjDSBL_GRAVITY)
        if on:
            self.model.opt.disableflags &= ~bit
        else:
            self.model.opt.disableflags |= bit

    def grasp(
        self,
        q_squeezed: object,
        ramp_time: float = GRASP_RAMP_TIME,
        settle_time: float = SETTLE_TIME,
        gravity: bool = True,
    ) -> None:
        """Ramp the servos to ``q_squeezed`` with gravity off, then settle (gravity on if asked).

        The expected object position becomes where it settled.
        """
        target = np.asarray(q_squeezed, dtype=float)
        start = self.command.copy()
        dt = self.model.opt.timestep
        n = max(1, round(ramp_time / dt))
        self._gravity(False)
        try:
            for k in range(n):
                self.step(start + min(1.0, (k + 1) / n) * (target - start))
        finally:
            self._gravity(gravity)
        self.hold(settle_time)
        self.expected = self.com

    def hold(self, duration: float) -> None:
        """Keep the current command for ``duration`` [s]."""
        for _ in range(max(0, round(duration / self.model.opt.timestep))):
            self.step(self.command)

    def follow(self, waypoints: object, step_time: float, expected_motion: object = None) -> None:
        """Track joint waypoints ``(K, nq)`` [rad], linear in between, ``step_time`` [s] each.

        The first segment starts from the current command. ``expected_motion`` ``(K, 3)``:
        the commanded motion of the object's centre at each waypoint [m] relative to now (for
        the drop test; default: it should stay).
        """
        w = np.atleast_2d(np.asarray(waypoints, dtype=float))
        if w.shape[1] != len(self.sim.joint_names) or not np.isfinite(w).all():
            raise InvalidInput(f"waypoints: expected finite (K, {len(self.sim.joint_names)}) [rad], got {w.shape}")
        dm = np.zeros((len(w), 3)) if expected_motion is None else np.asarray(expected_motion, dtype=float)
        if dm.shape != (len(w), 3):
            raise InvalidInput(f"expected_motion: expected shape ({len(w)}, 3), got {dm.shape}")
        m0 = self.expected.copy()
        n = max(1, round(step_time / self.model.opt.timestep))
        prev, prev_m = self.command.copy(), np.zeros(3)
        for target, tm in zip(w, dm, strict=True):
            for k in range(n):
                s = (k + 1) / n
                self.expected = m0 + prev_m + s * (tm - prev_m)
                self.step(prev + s * (target - prev))
            prev, prev_m = target, tm


# -------------------------------------------------------------------------------- results
def achieved_percent(commanded: np.ndarray, achieved: np.ndarray) -> float | None:
    """Achieved / commanded along the commanded direction [%], None for a zero command."""
    c = np.asarray(commanded, dtype=float)
    nc = float(c @ c)
    if nc == 0.0:
        return None
    return 100.0 * float(np.asarray(achieved, dtype=float) @ c) / nc


def uncommanded(commanded: np.ndarray, achieved: np.ndarray) -> np.ndarray:
    """The part of ``achieved`` perpendicular to ``commanded`` (all of it for a zero command)."""
    c = np.asarray(commanded, dtype=float)
    a = np.asarray(achieved, dtype=float)
    nc = float(c @ c)
    return a.copy() if nc == 0.0 else a - (float(a @ c) / nc) * c


def rotation_error(commanded: np.ndarray, achieved: np.ndarray) -> np.ndarray:
    """Rotation vector [rad] of ``exp(achieved) exp(commanded)^T`` (world axes; Pinocchio's SO(3))."""
    R = pin.exp3(np.asarray(achieved, dtype=float)) @ pin.exp3(np.asarray(commanded, dtype=float)).T
    return np.asarray(pin.log3(R), dtype=float)


@dataclass(frozen=True, eq=False)
class SimResult:
    """A plan executed in MuJoCo.

    Attributes:
        task: Task name (``"a"`` … ``"d"``) or ``""`` for a free plan.
        object_name: ``"sphere"``, ``"cube"`` or the object's label.
        material: Fingertip material name.
        plan_status: The plan's status (``"ok"`` / ``"failed"``; a failed plan runs its solved steps).
        commanded_translation: The plan's commanded translation, world frame [m].
        commanded_rotation: The plan's commanded rotation vector, world axes [rad].
        achieved_translation: Measured COM translation from the settled grasp to the end [m].
        achieved_rotation: Measured rotation vector of ``R_end R_start^T`` [rad].
        translation_percent: Achieved / commanded translation along the command [%] or None.
        rotation_percent: Achieved / commanded rotation along the command [%] or None.
        translation_error: Achieved − commanded translation, world frame [m]: the full vector,
            the motion that was not commanded included.
        rotation_error: Rotation vector of ``R_achieved R_commanded^T``, world axes [rad]: the
            full vector, the rotation that was not commanded included.
        dropped: Whether the object dropped.
        drop_time: When it dropped, from the start of the move [s], or None.
        grip_force: Finger -> measured normal force after settling [N].
        penetration: Finger -> measured pad penetration after settling [m].
        squeeze_depth: Finger -> commanded squeeze depth [m].
        settle_sag: COM offset after settling from where it was placed [m].
        contacts_end: Finger -> whether its pad touches the object at the end.
        start_state: ``qpos`` after settling (for pictures).
        end_state: ``qpos`` at the end (for pictures).
        sim: The simulated model.
        seconds: Wall time of the simulation [s].
    """

    task: str
    object_name: str
    material: str
    plan_status: str
    commanded_translation: np.ndarray
    commanded_rotation: np.ndarray
    achieved_translation: np.ndarray
    achieved_rotation: np.ndarray
    translation_percent: float | None
    rotation_percent: float | None
    translation_error: np.ndarray
    rotation_error: np.ndarray
    dropped: bool
    drop_time: float | None
    grip_force: Mapping[str, float]
    penetration: Mapping[str, float]
    squeeze_depth: Mapping[str, float]
    settle_sag: np.ndarray
    contacts_end: Mapping[str, bool]
    start_state: np.ndarray
    end_state: np.ndarray
    sim: SimModel
    seconds: float

    def to_json(self) -> dict:
        """JSON-ready dict (SI units: m, rad, N, s)."""
        vec = lambda v: [float(x) for x in v]  # noqa: E731
        return {
            "task": self.task,
            "object": self.object_name,
            "material": self.material,
            "plan_status": self.plan_status,
            "commanded": {
                "translation": vec(self.commanded_translation),
                "rotation_vector": vec(self.commanded_rotation),
            },
            "achieved": {
                "translation": vec(self.achieved_translation),
                "rotation_vector": vec(self.achieved_rotation),
            },
            "achieved_percent": {"translation": self.translation_percent, "rotation": self.rotation_percent},
            "error": {
                "translation": vec(self.translation_error),
                "rotation_vector": vec(self.rotation_error),
                "translation_norm": float(np.linalg.norm(self.translation_error)),
                "rotation_angle": float(np.linalg.norm(self.rotation_error)),
            },
            "uncommanded": {
                "translation": vec(uncommanded(self.commanded_translation, self.achieved_translation)),
                "rotation_vector": vec(uncommanded(self.commanded_rotation, self.achieved_rotation)),
            },
            "dropped": self.dropped,
            "drop_time": self.drop_time,
            "grip_force": dict(self.grip_force),
            "penetration": dict(self.penetration),
            "squeeze_depth": dict(self.squeeze_depth),
            "settle_sag": vec(self.settle_sag),
            "contacts_end": dict(self.contacts_end),
            "seconds": self.seconds,
        }


def _check_hand(hand: Hand, sim: SimModel) -> None:
    if hand_parameters(hand) != sim.params:
        raise InvalidInput(
            f"hand: expected the simulated hand's parameters {sim.params!r}, got {hand.params!r} "
            "(build the model with build_model(..., hand.params))"
        )
    if tuple(hand.joint_names) != sim.joint_names:
        raise InvalidInput(
            f"hand: expected the joints {', '.join(sim.joint_names)} of the simulated hand, got "
            f"{', '.join(hand.joint_names)} (plan on load_hand(params) of the same HandParameters)"
        )


def simulate_plan(
    plan: Plan,
    hand: Hand,
    *,
    settings: SimSettings | None = None,
    step_time: float = DEFAULT_STEP_TIME,
    hold_time: float = HOLD_TIME,
    drop_distance: float = DEFAULT_DROP_DISTANCE,
    waypoints: object = None,
    task: str = "",
    object_name: str | None = None,
    sim: SimModel | None = None,
    command_offset: object = None,
) -> SimResult:
    """Execute a plan in MuJoCo (module docstring) and measure the object's motion.

    Args:
        plan: The plan (its grasp, object and material set the scene).
        hand: The planner's hand, a generated one (its ``params`` build the MuJoCo model).
        settings: Simulation settings (default :class:`SimSettings`).
        step_time: Time per plan step [s] (> 0).
        hold_time: Hold after the last waypoint [s] (>= 0).
        drop_distance: Fall below the commanded height that counts as a drop [m].
        waypoints: Joint waypoints ``(K, nq)`` [rad] to run *instead of* the plan's steps
            (e.g. a deliberately impossible motion); the commanded motion stays the plan's.
        task: Task name for the result.
        object_name: Object name for the result (default: the object's label).
        sim: A model built for this plan's object and material (default: built here).
        command_offset: A constant error added to every joint command [rad], ``(nq,)`` (a
            servo's calibration error, :mod:`graspopt.sim.perturb`); default none.

    Returns:
        The :class:`SimResult`.

    Raises:
        MissingDependency: MuJoCo is not installed.
        InvalidInput: a hand whose joints differ from the simulated one; bad times.
        UnreachableTarget / OutsideJointLimits: a squeezed waypoint is out of reach.
    """
    t0 = time.perf_counter()
    if not (math.isfinite(step_time) and step_time > 0):
        raise InvalidInput(f"step_time: expected a finite value > 0 s, got {step_time!r}")
    if not (math.isfinite(hold_time) and hold_time >= 0):
        raise InvalidInput(f"hold_time: expected a finite value >= 0 s, got {hold_time!r}")
    g = plan.grasp
    params = hand_parameters(hand)
    model = sim if sim is not None else build_model(g.obj, plan.contact.material, params, settings=settings)
    _check_hand(hand, model)
    depths = squeeze_depths(model, hand, g.q, g.fingers)
    if waypoints is None:
        raw = np.array([s.q for s in plan.steps]) if plan.steps else np.array([g.q])
        motion = np.array([s.com - g.com for s in plan.steps]) if plan.steps else np.zeros((1, 3))
    else:
        raw = np.atleast_2d(np.asarray(waypoints, dtype=float))
        motion = np.zeros((len(raw), 3))
    offset = np.zeros(len(g.q)) if command_offset is None else np.asarray(command_offset, dtype=float)
    if offset.shape != g.q.shape or not np.isfinite(offset).all():
        raise InvalidInput(f"command_offset: expected {len(g.q)} finite values [rad], got {command_offset!r}")
    commands = np.array([squeezed(hand, q, depths) for q in raw]) + offset
    run = Simulation(model, g.q, drop_distance=drop_distance)
    run.grasp(squeezed(hand, g.q, depths) + offset)
    contacts = run.pad_contacts()
    grip = {f: contacts.get(f, (0.0, 0.0))[0] for f in g.fingers}
    pen = {f: contacts.get(f, (0.0, 0.0))[1] for f in g.fingers}
    start_com, start_quat, start_state = run.com, run.quat, run.state()
    sag = start_com - g.com
    t_move = run.time
    run.follow(commands, step_time, motion)
    run.hold(hold_time)
    end_contacts = run.pad_contacts()
    mujoco = run.mujoco
    translation = run.com - start_com
    rotation = _rotation_vector(mujoco, run.quat, start_quat)
    t_cmd = plan.displacement.translation
    w_cmd = plan.displacement.rotation_vector
    return SimResult(
        task=task,
        object_name=object_name if object_name is not None else g.obj.label,
        material=model.material,
        plan_status=plan.status,
        commanded_translation=t_cmd.copy(),
        commanded_rotation=w_cmd.copy(),
        achieved_translation=translation,
        achieved_rotation=rotation,
        translation_percent=achieved_percent(t_cmd, translation),
        rotation_percent=achieved_percent(w_cmd, rotation),
        translation_error=translation - t_cmd,
        rotation_error=rotation_error(w_cmd, rotation),
        dropped=run.dropped,
        drop_time=None if run.drop_time is None else run.drop_time - t_move,
        grip_force=MappingProxyType(grip),
        penetration=MappingProxyType(pen),
        squeeze_depth=MappingProxyType(depths),
        settle_sag=sag,
        contacts_end=MappingProxyType({f: f in end_contacts for f in g.fingers}),
        start_state=start_state,
        end_state=run.state(),
        sim=model,
        seconds=time.perf_counter() - t0,
    )


def _object(obj: str | GraspedObject) -> tuple[str, GraspedObject | str]:
    if isinstance(obj, GraspedObject):
        return obj.label, obj
    if obj in PAPER_OBJECTS:
        return obj, obj
    parsed = parse_object(obj)
    kind = obj.partition(":")[0]
    default = PAPER_OBJECTS.get(kind)
    same = default is not None and parsed.half_width == default.half_width
    return (kind if same else parsed.label), (kind if same else parsed)


def simulate_task(
    task: str | Task,
    obj: str | GraspedObject,
    material: str,
    *,
    hand: Hand | None = None,
    settings: SimSettings | None = None,
    step_time: float = DEFAULT_STEP_TIME,
) -> SimResult:
    """Plan one of the paper's tasks (:func:`graspopt.planning.tasks.run_task`) and execute it.

    Args:
        task: ``"a"`` … ``"d"`` or a :class:`~graspopt.planning.tasks.Task`.
        obj: ``"sphere"``, ``"cube"``, ``"sphere:70"``, ``"cube:70"`` or an object.
        material: Fingertip material name.
        hand: The planner's hand (default: the prototype, ``load_hand()``).
        settings: Simulation settings.
        step_time: Time per plan step [s].

    Raises:
        InvalidInput: an unknown task or object.
    """
    if isinstance(task, str) and task not in TASKS:
        raise InvalidInput(f"task: expected one of {', '.join(TASKS)}, got {task!r}")
    h = load_hand() if hand is None else hand
    name, o = _object(obj)
    result = run_task(h, task, o, material)
    return simulate_plan(
        result.plan, h, settings=settings, step_time=step_time, task=result.task.name, object_name=name
    )


def simulate_motion(
    displacement: Displacement,
    obj: str | GraspedObject,
    material: str,
    *,
    hand: Hand | None = None,
    solver: str = "auto",
    steps: int | None = None,
    settings: SimSettings | None = None,
    step_time: float = DEFAULT_STEP_TIME,
) -> SimResult:
    """Plan any displacement of the object from the paper's start and execute it in MuJoCo.

    Args:
        displacement: The object's commanded motion (world frame, about its centre of mass).
        obj: ``"sphere"``, ``"cube"``, ``"sphere:70"``, ``"cube:70"`` or an object.
        material: Fingertip material name.
        hand: A generated hand (default: the prototype); its parameters build the model.
        solver: The planner's solver (``"auto"``, ``"closed-form"``, ``"casadi"``).
        steps: Plan steps (default: the planner's, 1 mm / 1° per step).
        settings: Simulation settings.
        step_time: Time per plan step [s].

    Raises:
        InvalidInput: a hand the simulation cannot build, an unknown object.
    """
    h = load_hand() if hand is None else hand
    hand_parameters(h)  # refuse a hand the simulation cannot build before planning
    name, o = _object(obj)
    grasp = initial_grasp(h, PAPER_OBJECTS[o] if isinstance(o, str) else o)
    p = plan(h, grasp, displacement, material, solver=solver, steps=steps)
    return simulate_plan(p, h, settings=settings, step_time=step_time, object_name=name)


def simulate_tasks(
    tasks: Sequence[str] = ("a", "b", "c", "d"),
    objects: Sequence[str | GraspedObject] = ("sphere",),
    materials: Sequence[str] = ("ecoflex-00-30",),
    *,
    hand: Hand | None = None,
    settings: SimSettings | None = None,
) -> list[dict]:
    """Plan and simulate every task × object × material (that nesting order), as JSON dicts.

    For ``graspopt simulate``: each dict has ``task``, ``object``, ``material``,
    ``commanded`` and ``achieved`` (``translation`` [m], ``rotation_vector`` [rad]),
    ``achieved_percent`` (``translation``, ``rotation`` [%] or None), ``dropped``, and the
    extras of :meth:`SimResult.to_json` (grip force [N], squeeze depth [m], …).

    Raises:
        MissingDependency: MuJoCo is not installed.
        InvalidInput / UnknownMaterial: an unknown task, object or material.
    """
    h = load_hand() if hand is None else hand
    return [
        simulate_task(t, o, m, hand=h, settings=settings).to_json() for t in tasks for o in objects for m in materials
    ]


def text_table(rows: Sequence[Mapping]) -> str:
    """The rows of :func:`simulate_tasks` as a text table (mm, degrees, %).

    One line per commanded quantity (a translation along its axis, a rotation about its
    axis), beside the paper's experimental row of Table III for the same task. "full error"
    is the norm of the whole error vector — ``|achieved − commanded|`` [mm], or the angle of
    ``R_achieved R_commanded^T`` [deg] — the motion that was not commanded included.
    """
    from ..planning.tasks import PAPER_TABLE_III
    from ..units import table

    out = []
    for r in rows:
        paper = {label: (cmd, got) for label, cmd, got in PAPER_TABLE_III.get(r["task"], ())}
        cmd_t = np.asarray(r["commanded"]["translation"])
        cmd_w = np.asarray(r["commanded"]["rotation_vector"])
        got_t = np.asarray(r["achieved"]["translation"])
        got_w = np.asarray(r["achieved"]["rotation_vector"])
        quantities = []
        if np.any(cmd_t):
            i = int(np.argmax(np.abs(cmd_t)))
            label = f"T~{'xyz'[i]} [mm]"
            err = 1e3 * r["error"]["translation_norm"]
            quantities.append((label, 1e3 * cmd_t[i], 1e3 * got_t[i], r["achieved_percent"]["translation"], err))
        if np.any(cmd_w):
            i = int(np.argmax(np.abs(cmd_w)))
            label = f"R~{'xyz'[i]} [deg]"
            percent = r["achieved_percent"]["rotation"]
            err = math.degrees(r["error"]["rotation_angle"])
            quantities.append((label, math.degrees(cmd_w[i]), math.degrees(got_w[i]), percent, err))
        for label, commanded, achieved, percent, err in quantities:
            p_cmd, p_got = paper.get(label, (math.nan, math.nan))
            out.append(
                [
                    r["task"],
                    r["object"],
                    r["material"],
                    label,
                    f"{commanded:.2f}",
                    f"{achieved:.2f}",
                    "-" if percent is None else f"{percent:.1f}",
                    f"{err:.2f}",
                    f"{p_got:.2f}" if math.isfinite(p_got) else "-",
                    f"{100.0 * p_got / p_cmd:.1f}" if math.isfinite(p_got) else "-",
                    "YES" if r["dropped"] else "no",
                ]
            )
    return table(
        [
            "task",
            "object",
            "material",
            "quantity",
            "commanded",
            "simulated",
            "sim %",
            "full error [mm|deg]",
            "paper exp.",
            "paper %",
            "dropped",
        ],
        out,
    )
