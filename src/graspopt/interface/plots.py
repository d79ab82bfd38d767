"""Figures: a plan drawn like the paper's Fig. 10 (needs matplotlib, the ``studies`` extra).

Side view of the finger plane (world XZ at θ1 = 0): the fingers at the start in blue, the
chosen solution at the end in red and the other elbow branch in green (Fig. 10's colours),
the object at the start (dashed) and at the end, and the object frames O (start) and G (end).
Optionally (``cones=True``) the paper's central idea at the end of the plan: each contact's
double-sided friction cone (half-angle λ = atan μ about the pad normal, projected on the
plane), the line between the two clearance boxes that lies in both cones with the largest
margin, and that margin. Millimetres on the axes.

The functions draw on the matplotlib ``ax`` they are given, or on a new
:class:`matplotlib.figure.Figure` (not pyplot's: no global state, no backend switch), and
return the axes; saving is the caller's (``ax.figure.savefig(...)``;
:func:`graspopt.interface.outputs.save_figure` for the command line).
"""

from __future__ import annotations

import textwrap

import numpy as np
import pinocchio as pin

from ..contact.equilibrium import equilibrium
from ..errors import GraspoptError, InvalidInput
from ..model.grasp import distal_angle_keeping_beta
from ..model.hand import Hand
from ..model.objects import Cube, Sphere
from ..planning.planner import Plan
from ..planning.tasks import TaskResult
from ..solvers.closed_form import closed_form

__all__ = ["draw_cones", "finger_polyline", "plot_plan", "plot_task", "task_figure_name"]

#: Length of the drawn cones, each side of the contact [mm].
CONE_LENGTH_MM = 25.0


def _axes(ax, figsize: tuple[float, float] = (5.2, 5.0)):  # noqa: ANN001, ANN202
    """``ax``, or the axes of a new stand-alone Figure (no pyplot: no global backend)."""
    if ax is not None:
        return ax
    try:
        from matplotlib.figure import Figure
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise InvalidInput("plots need matplotlib: pip install 'graspopt[studies]'") from exc
    return Figure(figsize=figsize, dpi=120).add_subplot()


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


def draw_cones(ax, hand: Hand, q: object, material: object, fingers: tuple[str, ...]):  # noqa: ANN001, ANN201
    """Draw the friction cones, the best holding line and the margin of a grasp on ``ax``.

    Each contact's double-sided cone (half-angle λ about the pad normal n, both ways along n)
    is drawn in the XZ plane as two wedges :data:`CONE_LENGTH_MM` long, from n projected on
    the plane. The line between the two clearance boxes with the largest margin (one of the
    paper's 16) is drawn solid when it lies in both cones (the grasp holds) and dotted when
    not, labelled with the margin [deg].

    Args:
        ax: The matplotlib axes (millimetres, world X horizontal, Z vertical).
        hand: The hand.
        q: Configuration [rad].
        material: Fingertip material (name, Material or SoftContact).
        fingers: The two grasping fingers whose pair is drawn.

    Returns:
        The grasp equilibrium that was drawn.
    """
    import matplotlib.patches as mpatches

    eq = equilibrium(hand, q, material, fingers=fingers)
    pair = eq.pair
    lam = float(pair.friction_angle)
    for point, normal in ((pair.points_a, pair.normal_a), (pair.points_b, pair.normal_b)):
        centre = 1e3 * np.asarray(point).mean(axis=0)[[0, 2]]
        n = np.asarray(normal)[[0, 2]]
        if np.linalg.norm(n) < 1e-9:  # the normal is perpendicular to the plane: no wedge to draw
            continue
        n = n / np.linalg.norm(n)
        for side in (1.0, -1.0):
            edges = []
            for a in (lam, -lam):
                c, s = np.cos(a), np.sin(a)
                edges.append(centre + side * CONE_LENGTH_MM * np.array([c * n[0] - s * n[1], s * n[0] + c * n[1]]))
            wedge = mpatches.Polygon([centre, *edges], closed=True, color="tab:orange", alpha=0.25, lw=0)
            ax.add_patch(wedge)
    k = int(pair.best_line)
    line = 1e3 * np.asarray(pair.lines)[k][:, [0, 2]]
    margin = float(pair.margin)
    ax.plot(
        line[:, 0],
        line[:, 1],
        "-" if bool(pair.holds) else ":",
        color="tab:orange",
        lw=1.6,
        label=f"friction cones (λ {np.degrees(lam):.1f}°), best line: margin {np.degrees(margin):+.2f}°",
    )
    return eq


def plot_plan(p: Plan, *, ax=None, title: str | None = None, cones: bool = False):  # noqa: ANN001, ANN201
    """Draw a plan like the paper's Fig. 10.

    Args:
        p: The plan.
        ax: matplotlib axes to draw on; None draws on a new stand-alone Figure.
        title: The title (default: the object and the material).
        cones: Also draw the friction cones, the best holding line and the margin at the
            plan's last solved step (:func:`draw_cones`).

    Returns:
        The axes (``ax.figure`` is the figure; save it with ``ax.figure.savefig(path)``).
    """
    ax = _axes(ax)
    hand, g = p.grasp.hand, p.grasp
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
    if cones:
        draw_cones(ax, hand, p.final_q if p.steps else g.q, p.contact, tuple(g.fingers[:2]))
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("z [mm]")
    status = "" if p.ok else f" — FAILED at step {p.failed_step}"
    ax.set_title(textwrap.fill(title or f"{g.obj.label}, {p.contact.material.name}", 60) + status, fontsize=9)
    ax.legend(loc="lower right", fontsize=7 if cones else 8)
    ax.grid(alpha=0.3)
    ax.figure.tight_layout()
    return ax


def task_figure_name(result: TaskResult, suffix: str = "png") -> str:
    """The file name of a task's figure: ``task_<t>_<object>_<material>.<suffix>``."""
    return f"task_{result.task.name}_{result.object_name}_{result.material}.{suffix}"


def plot_task(result: TaskResult, *, ax=None, cones: bool = False):  # noqa: ANN001, ANN201
    """Draw one planned task (:func:`plot_plan` with the task in the title); returns the axes."""
    title = f"({result.task.name}) {result.task.description}: {result.plan.grasp.obj.label}, {result.material}"
    return plot_plan(result.plan, ax=ax, title=title, cones=cones)
