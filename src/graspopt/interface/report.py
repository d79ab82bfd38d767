"""Plans and tasks as JSON-ready dictionaries (SI units) and as text tables (mm, degrees).

The JSON fields are stable and documented in the README ("JSON output").
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..model.objects import Cube, GraspedObject, Sphere
from ..planning.planner import Plan
from ..planning.tasks import PAPER_TABLE_III, TaskResult
from ..units import deg, mm, table

__all__ = ["achieved_motion", "object_json", "plan_json", "table", "task_rows"]


def _vec(v: object) -> list[float]:
    return [float(x) for x in np.asarray(v, dtype=float).ravel()]


def object_json(obj: GraspedObject) -> dict:
    """The object: kind, size [m] and centre of mass at the start [m]."""
    size = obj.diameter if isinstance(obj, Sphere) else obj.size if isinstance(obj, Cube) else None
    return {"kind": type(obj).__name__.lower(), "size": size, "com": _vec(obj.com)}


def plan_json(p: Plan) -> dict:
    """A plan as a JSON-ready dict (SI units: m, rad)."""
    hand = p.grasp.hand
    return {
        "urdf": str(hand.urdf) if hand.urdf else None,
        "joint_names": list(hand.joint_names),
        "contact_frames": {f: hand.finger(f).contact_frame for f in p.grasp.fingers},
        "object": object_json(p.grasp.obj),
        "material": p.contact.material.name,
        "contact": {
            "clearance_radius": p.contact.clearance_radius,
            "friction_coefficient": p.contact.friction_coefficient,
        },
        "solver": p.solver,
        "displacement": {
            "translation": _vec(p.displacement.translation),
            "rotation_vector": _vec(p.displacement.rotation_vector),
        },
        "initial_q": _vec(p.grasp.q),
        "status": p.status,
        "failed_step": p.failed_step,
        "reason": p.reason,
        "n_steps": p.n_steps,
        "fraction_reached": p.fraction_reached,
        "stopped_because": p.stopped_because,
        "failed_attempts": p.failed_attempts,
        "redundancy": p.redundancy,
        "seconds": p.seconds,
        "theta1_domain": {
            f: {"sub": list(d.sub) if d.sub else None, "main": list(d.main) if d.main else None}
            for f, d in p.domains.items()
        },
        "steps": [
            {
                "index": s.index,
                "fraction": s.fraction,
                "q": _vec(s.q),
                "com": _vec(s.com),
                "targets": {f: _vec(v) for f, v in s.targets.items()},
                "contacts": {f: _vec(v) for f, v in s.contacts.items()},
                "beta_error": dict(s.beta_error),
                "redundancy": s.redundancy,
                "branch": {f: (list(b) if b else None) for f, b in s.branch.items()},
                "theta1_in_domain": dict(s.theta1_in_domain),
                "equilibrium": {"holds": bool(s.equilibrium.holds), "margin": float(s.equilibrium.margin)},
            }
            for s in p.steps
        ],
    }


def achieved_motion(p: Plan) -> tuple[np.ndarray, np.ndarray]:
    """The object motion that the planned joints produce, recovered from FK alone.

    Two contact points fix a rigid motion only up to a turn about the line joining them, so
    the rotation is measured about the commanded rotation's axis (or, for a pure translation,
    about the normal of the plane of the contact line and the world z axis), as the angle the
    contact line turns in the plane perpendicular to it. The centre of mass then follows the
    contacts' midpoint rigidly: ``m = mid1 + R (m0 − mid0)``.

    Returns:
        ``(translation [m] (3,), rotation_vector [rad] (3,))``.
    """
    g = p.grasp
    final = p.steps[-1] if p.steps else None
    if final is None:
        return np.zeros(3), np.zeros(3)
    f0, f1 = g.fingers[:2]
    c0 = [g.contacts[f0], g.contacts[f1]]
    c1 = [final.contacts[f0], final.contacts[f1]]
    v0, v1 = c0[1] - c0[0], c1[1] - c1[0]
    axis = p.displacement.rotation_vector
    if np.linalg.norm(axis) > 0:
        axis = axis / np.linalg.norm(axis)
    else:
        n = np.cross(v0, [0.0, 0.0, 1.0])
        axis = n / np.linalg.norm(n) if np.linalg.norm(n) > 0 else np.array([0.0, 1.0, 0.0])
    p0 = v0 - (v0 @ axis) * axis
    p1 = v1 - (v1 @ axis) * axis
    angle = math.atan2(float(np.cross(p0, p1) @ axis), float(p0 @ p1))
    rotvec = angle * axis
    import pinocchio as pin  # local: only this function needs it

    R = np.array(pin.exp3(rotvec))
    mid0, mid1 = 0.5 * (c0[0] + c0[1]), 0.5 * (c1[0] + c1[1])
    # COM follows the contacts' midpoint rigidly: m1 = mid1 + R (m0 − mid0).
    com1 = mid1 + R @ (g.com - mid0)
    return com1 - g.com, rotvec


def task_rows(results: Sequence[TaskResult]) -> list[dict]:
    """One row per task result: commanded, planned (from FK), error and the final margin."""
    rows = []
    for r in results:
        p = r.plan
        t_cmd, w_cmd = p.displacement.translation, p.displacement.rotation_vector
        t_got, w_got = achieved_motion(p) if p.ok else (np.full(3, math.nan), np.full(3, math.nan))
        rows.append(
            {
                "task": r.task.name,
                "object": r.object_name,
                "material": r.material,
                "status": p.status,
                "reason": p.reason,
                "steps": len(p.steps),
                "commanded": {"translation": _vec(t_cmd), "rotation_vector": _vec(w_cmd)},
                "planned": {"translation": _vec(t_got), "rotation_vector": _vec(w_got)} if p.ok else None,
                "max_contact_error": max((s.max_contact_error for s in p.steps), default=0.0),
                "max_beta_error": max((abs(e) for s in p.steps for e in s.beta_error.values()), default=0.0),
                "holds_throughout": p.holds_throughout,
                "final_margin": float(p.steps[-1].equilibrium.margin) if p.steps else None,
                "min_margin": min((float(s.equilibrium.margin) for s in p.steps), default=None),
                "seconds": p.seconds,
            }
        )
    return rows


def task_table(rows: Sequence[dict]) -> str:
    """The Table III-like text table: commanded, planned (FK) and the paper's experiment."""
    out = []
    for r in rows:
        paper = PAPER_TABLE_III[r["task"]]
        cmd = r["commanded"]
        got = r["planned"]
        for label, commanded, experiment in paper:
            if label.startswith("T"):
                axis = "xyz".index(label[2])
                ours = mm(got["translation"][axis]) if got else float("nan")
                target = mm(cmd["translation"][axis])
            else:
                axis = "xyz".index(label[2])
                ours = deg(got["rotation_vector"][axis]) if got else float("nan")
                target = deg(cmd["rotation_vector"][axis])
            out.append(
                [
                    r["task"],
                    r["object"],
                    r["material"],
                    label,
                    target,
                    ours,
                    experiment,
                    commanded,
                    "yes" if r["holds_throughout"] else "NO",
                    deg(r["final_margin"]) if r["final_margin"] is not None else "-",
                ]
            )
    return table(
        [
            "task",
            "object",
            "material",
            "quantity",
            "target",
            "planned (FK)",
            "paper exp.",
            "paper sim.",
            "holds",
            "margin end [deg]",
        ],
        out,
    )
