"""Figures: a plan drawn like the paper's Fig. 10 (needs matplotlib, the ``studies`` extra).

Side view of the finger plane (world XZ at θ1 = 0): the fingers at the start in blue, the
chosen solution at the end in red and the other elbow branch in green (Fig. 10's colours),
the object at the start (dashed) and at the end, and the object frames O (start) and G (end).
Millimetres on the axes.
"""

from __future__ import annotations

import os
import textwrap
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..errors import GraspoptError, InvalidInput
from ..model.grasp import distal_angle_keeping_beta
from ..model.hand import Hand
from ..model.objects import Cube, Sphere
from ..planning.planner import Plan
from ..planning.tasks import TaskResult
from ..solvers.closed_form import closed_form

__all__ = ["finger_polyline", "plot_plan", "plot_task"]


def _pyplot():  # noqa: ANN202
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise InvalidInput("plots need matplotlib: pip install 'graspopt[studies]'") from exc
    return plt


def finger_polyline(hand: Hand, finger: str, q: object) -> np.ndarray:
    """World positions of a finger's joints and contact point at ``q``, ``(k + 1, 3)`` [m]."""
    f = hand.finger(finger)
    qq = hand.check_q(q)
    data = hand.model.createData()
    pin.framesForwardKinematics(hand.model, data, qq)
    pts = [data.oMi[j].translation for j in f.joint_ids] + [data.oMf[f.contact_frame_id].translation]
    return np.array(pts)


def _other_branch(p: Plan) -> np.ndarray | None:
    """The final configuration with every finger on its other elbow branch (closed form)."""
    if p.solver != "closed-form" or not p.steps:
        return None
    hand, g, last = p.grasp.hand, p.grasp, p.steps[-1]
    q = last.q.copy()
    try:
        for f in g.fingers:
            reach, elbow = last.branch[f]
            omega = distal_angle_keeping_beta(hand, f, last.targets[f], last.com, g.betas[f], reach)
            sols = closed_form(hand, f, last.targets[f], omega, q_near=last.q, respect_limits=False).branches
            other = [s for s in sols if s.reach == reach and s.elbow != elbow]
            if not other:
                return None
            q = other[0].apply(hand, q)
    except GraspoptError:
        return None
    return q


def _draw_object(ax, obj, com: np.ndarray, angle_y: float, **kw) -> None:  # noqa: ANN001
    import matplotlib.patches as mpatches

    c = 1e3 * com[[0, 2]]
    if isinstance(obj, Sphere):
        ax.add_patch(mpatches.Circle(c, 500 * obj.diameter, fill=False, **kw))
    elif isinstance(obj, Cube):
        h = 500 * obj.size
        corners = np.array([[-h, -h], [h, -h], [h, h], [-h, h]])
        # A turn about +y by θ maps (x, z) to (x cos θ + z sin θ, −x sin θ + z cos θ).
        ct, st = np.cos(angle_y), np.sin(angle_y)
        rot = np.array([[ct, st], [-st, ct]])
        ax.add_patch(mpatches.Polygon(c + corners @ rot.T, closed=True, fill=False, **kw))


def _draw_frame(ax, com: np.ndarray, angle_y: float, label: str, color: str) -> None:  # noqa: ANN001
    c = 1e3 * com[[0, 2]]
    ct, st = np.cos(angle_y), np.sin(angle_y)
    for v in (np.array([ct, -st]), np.array([st, ct])):
        ax.annotate("", xy=c + 12 * v, xytext=c, arrowprops={"arrowstyle": "->", "color": color, "lw": 1.2})
    ax.text(c[0] - 6, c[1] - 6, label, color=color, fontsize=9)


def plot_plan(p: Plan, path: str | os.PathLike[str], title: str | None = None) -> Path:
    """Draw a plan like the paper's Fig. 10 and save it as a PNG.

    Returns:
        The path written.
    """
    plt = _pyplot()
    hand, g = p.grasp.hand, p.grasp
    fig, ax = plt.subplots(figsize=(5.2, 5.0), dpi=120)
    other = _other_branch(p)
    angle_end = float(p.displacement.fraction(1.0).rotation_vector[1]) if p.steps else 0.0
    com_end = p.steps[-1].com if p.steps else g.com
    for f in g.fingers:
        start = 1e3 * finger_polyline(hand, f, g.q)
        ax.plot(
            start[:, 0],
            start[:, 2],
            "o-",
            color="tab:blue",
            lw=2.5,
            ms=4,
            label="initial" if f == g.fingers[0] else None,
        )
        if other is not None:
            alt = 1e3 * finger_polyline(hand, f, other)
            ax.plot(
                alt[:, 0],
                alt[:, 2],
                "o--",
                color="tab:green",
                lw=1.8,
                ms=3,
                label="other branch" if f == g.fingers[0] else None,
            )
        if p.steps:
            end = 1e3 * finger_polyline(hand, f, p.final_q)
            ax.plot(
                end[:, 0],
                end[:, 2],
                "o-",
                color="tab:red",
                lw=2.0,
                ms=4,
                label="planned" if f == g.fingers[0] else None,
            )
    _draw_object(ax, g.obj, g.com, 0.0, color="0.5", ls="--", lw=1.0)
    _draw_object(ax, g.obj, com_end, angle_end, color="k", lw=1.2)
    _draw_frame(ax, g.com, 0.0, "O", "0.4")
    _draw_frame(ax, com_end, angle_end, "G", "k")
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("z [mm]")
    status = "" if p.ok else f" — FAILED at step {p.failed_step}"
    ax.set_title(textwrap.fill(title or f"{g.obj.label}, {p.contact.material.name}", 60) + status, fontsize=9)
    ax.legend(loc="lower right", fontsize=8)
    ax.grid(alpha=0.3)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)
    return out


def plot_task(result: TaskResult, folder: str | os.PathLike[str]) -> Path:
    """Draw one planned task into ``folder/task_<t>_<object>_<material>.png``."""
    name = f"task_{result.task.name}_{result.object_name}_{result.material}.png"
    title = f"({result.task.name}) {result.task.description}: {result.plan.grasp.obj.label}, {result.material}"
    return plot_plan(result.plan, Path(folder) / name, title=title)
