"""Fig. 11's stamping test in MuJoCo: where the contact sits on the fingertip through a task.

The paper inks the fingertip's centre and reads the mark the pad leaves on masking tape on the
object: a clear mark = the grasp was kept ("hard press"), a smeared one = the pad escaped
(slid), an elongated one = it rolled. Here MuJoCo's pad–object contact point is tracked at
every plan step of a task, in two frames: the **pad's** (the contact body carrying the pad
geom: where on the fingertip the mark is) and the **object's** (where on the tape it lands).
From the settled grasp onwards, per finger:

- ``pad_travel``: largest distance of the contact point from its start on the pad [m];
- ``object_travel``: the same on the object's surface [m];
- ``slip``: the largest |object_travel(t) − pad_travel(t)| [m]: rolling without slipping
  moves the contact by the same arc on both surfaces, sliding moves it on one only.

A finger's grasp is **escaped** when its pad lost the object at some step, the object
dropped, or the contact slid by more than the patch radius a (``slip > a``); else **rolled**
when the contact moved more than a on the pad; else **held**. The task's class is the worst
of its fingers'. ``a`` is the contact patch radius measured at the settled grasp, from
MuJoCo's penetration δ by Hertz's geometry, ``a = √(R* δ)`` (R* the effective radius of pad
and object: ``(1/R_pad + 1/R_obj)⁻¹`` on the sphere, R_pad on the cube's flat face; Johnson,
*Contact Mechanics*, 1985, §4.2). The patch area is ``π a²`` on the sphere and, for the
capsule pad on the cube's face (a line contact), the strip ``2 a × L`` (L the straight pad
length): the paper's "close to a circle" and "close to a line".
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from ..errors import InvalidInput
from ..model.hand import Hand, load_hand
from ..model.objects import Sphere
from ..planning.tasks import TASKS, run_task
from .model import SimSettings, build_model, hand_parameters
from .perturb import DEFAULT_SERVO_STD, Perturbation, apply
from .run import DEFAULT_STEP_TIME, Simulation, squeeze_depths, squeezed

__all__ = ["CLASSES", "FingerStamp", "StampResult", "stamp_task"]

#: The classes of Fig. 11 (b)–(d), best first.
CLASSES = ("held", "rolled", "escaped")


@dataclass(frozen=True)
class FingerStamp:
    """One finger's contact track through a task.

    Attributes:
        finger: Finger name.
        patch_radius: Contact patch radius a at the settled grasp [m].
        patch_area: Contact patch area at the settled grasp [m²] (module docstring).
        pad_travel: Largest distance of the contact from its start, on the pad [m] (None: no
            contact at the start).
        object_travel: Largest distance of the contact from its start, on the object [m] (or None).
        slip: Largest |object travel − pad travel| [m] (or None).
        lost: Whether the pad lost the object at some plan step.
        track: Per plan step, the contact point in the pad's frame [m] (NaN where lost).
        label: ``"held"``, ``"rolled"`` or ``"escaped"``.
    """

    finger: str
    patch_radius: float
    patch_area: float
    pad_travel: float | None
    object_travel: float | None
    slip: float | None
    lost: bool
    track: np.ndarray
    label: str


@dataclass(frozen=True)
class StampResult:
    """Fig. 11's analogue for one task, object and material.

    Attributes:
        task: Task name.
        object_name: ``"sphere"`` or ``"cube"``.
        material: Fingertip material.
        dropped: Whether the object dropped.
        fingers: Finger -> its :class:`FingerStamp`.
        label: The task's class: the worst of its fingers'.
    """

    task: str
    object_name: str
    material: str
    dropped: bool
    fingers: Mapping[str, FingerStamp]
    label: str


def _contact(run: Simulation, finger: str) -> tuple[np.ndarray, float] | None:
    """World position of the finger's pad–object contact (force-weighted mean) and its depth."""
    sim, d = run.sim, run.data
    pad = sim.pad_geoms[finger]
    points, weights, depth = [], [], 0.0
    f6 = np.zeros(6)
    for i in range(d.ncon):
        con = d.contact[i]
        if pad not in (int(con.geom1), int(con.geom2)):
            continue
        run.mujoco.mj_contactForce(run.model, d, i, f6)
        points.append(np.array(con.pos))
        weights.append(max(float(f6[0]), 1e-12))
        depth = max(depth, -float(con.dist))
    if not points:
        return None
    w = np.array(weights)
    return (w[:, None] * np.array(points)).sum(0) / w.sum(), depth


def _in_body(run: Simulation, body: int, p: np.ndarray) -> np.ndarray:
    R = run.data.xmat[body].reshape(3, 3)
    return R.T @ (p - run.data.xpos[body])


def stamp_task(
    task: str,
    obj: str,
    material: str,
    *,
    hand: Hand | None = None,
    settings: SimSettings | None = None,
    step_time: float = DEFAULT_STEP_TIME,
    seed: int | None = None,
    servo_std: float = DEFAULT_SERVO_STD,
) -> StampResult:
    """Plan one of the paper's tasks, execute it in MuJoCo and track the contacts (module docstring).

    Args:
        task: ``"a"`` … ``"d"``.
        obj: ``"sphere"`` or ``"cube"`` (the paper's 70 mm objects).
        material: Fingertip material name.
        hand: A generated hand (default: the prototype).
        settings: Simulation settings.
        step_time: Time per plan step [s].
        seed: Perturb the model and the servos as :mod:`graspopt.sim.perturb` does (None: not).
        servo_std: σ of the servo error of a perturbed trial [rad].

    Raises:
        InvalidInput: an unknown task or object, a hand the simulation cannot build.
    """
    h = load_hand() if hand is None else hand
    params = hand_parameters(h)
    if task not in TASKS:
        raise InvalidInput(f"task: expected one of {', '.join(TASKS)}, got {task!r}")
    result = run_task(h, task, obj, material)
    plan = result.plan
    g = plan.grasp
    sim = build_model(g.obj, material, params, settings=settings)
    depths = squeeze_depths(sim, h, g.q, g.fingers)
    offset = np.zeros(len(g.q))
    if seed is not None:
        p = Perturbation.draw(seed, sim, servo_std=servo_std)
        apply(sim, p)
        offset = p.joint_offset
    raw = np.array([s.q for s in plan.steps]) if plan.steps else np.array([g.q])
    motion = np.array([s.com - g.com for s in plan.steps]) if plan.steps else np.zeros((1, 3))
    run = Simulation(sim, g.q)
    run.grasp(squeezed(h, g.q, depths) + offset)
    pad_body = {f: int(sim.model.geom_bodyid[sim.pad_geoms[f]]) for f in g.fingers}
    tracks: dict[str, list[np.ndarray]] = {f: [] for f in g.fingers}
    on_obj: dict[str, list[np.ndarray]] = {f: [] for f in g.fingers}
    start_depth: dict[str, float] = {}

    def record() -> None:
        for f in g.fingers:
            c = _contact(run, f)
            if c is None:
                tracks[f].append(np.full(3, np.nan))
                on_obj[f].append(np.full(3, np.nan))
                continue
            p, depth = c
            start_depth.setdefault(f, depth)
            tracks[f].append(_in_body(run, pad_body[f], p))
            on_obj[f].append(_in_body(run, sim.object_body, p))

    record()
    for k, q in enumerate(raw):
        run.follow(
            (squeezed(h, q, depths) + offset)[None, :], step_time, motion[k][None, :] - (motion[k - 1] if k else 0.0)
        )
        record()
    r_pad = params.fingertip_radius
    sphere = isinstance(g.obj, Sphere)
    r_eff = 1.0 / (1.0 / r_pad + 1.0 / g.obj.half_width) if sphere else r_pad
    length = sim.settings.pad_below + sim.settings.pad_above
    stamps = {}
    for f in g.fingers:
        pad, ob = np.array(tracks[f]), np.array(on_obj[f])
        lost = bool(np.isnan(pad).any())
        a = math.sqrt(r_eff * start_depth.get(f, 0.0))
        area = math.pi * a * a if sphere else 2.0 * a * length
        travel_p = travel_o = slip = None  # no contact at the start: nothing to measure from
        if not np.isnan(pad[0]).any():
            dp = np.linalg.norm(pad - pad[0], axis=1)
            do = np.linalg.norm(ob - ob[0], axis=1)
            travel_p, travel_o = float(np.nanmax(dp)), float(np.nanmax(do))
            slip = float(np.nanmax(np.abs(do - dp)))
        if lost or run.dropped or slip is None or slip > a:
            label = "escaped"
        elif travel_p is not None and travel_p > a:
            label = "rolled"
        else:
            label = "held"
        stamps[f] = FingerStamp(f, a, area, travel_p, travel_o, slip, lost, pad, label)
    worst = max((s.label for s in stamps.values()), key=CLASSES.index)
    return StampResult(task, obj, material, run.dropped, MappingProxyType(stamps), worst)
