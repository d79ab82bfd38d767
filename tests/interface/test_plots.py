"""Plots draw on the axes they are given, return them, and draw the friction cones on request."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402

from graspopt.contact.equilibrium import equilibrium  # noqa: E402
from graspopt.contact.materials import resolve_contact  # noqa: E402
from graspopt.interface.plots import CONE_LENGTH_MM, plot_plan, plot_task  # noqa: E402
from graspopt.model.objects import Displacement  # noqa: E402
from graspopt.planning.planner import plan  # noqa: E402
from graspopt.planning.tasks import run_task  # noqa: E402


@pytest.fixture(scope="module")
def rotated(hand, starts):
    motion = Displacement(translation=(0.004, 0.0, 0.003), rotation_vector=(0.0, math.radians(8), 0.0))
    return plan(hand, starts["cube"], motion, "dragon-skin-30", steps=4)


def test_draws_on_the_given_axes_and_returns_them(rotated) -> None:
    ax = Figure().add_subplot()
    assert plot_plan(rotated, ax=ax) is ax
    assert len(ax.lines) > 0 and ax.get_xlabel() == "x [mm]"
    own = plot_plan(rotated)
    assert isinstance(own.figure, Figure) and own is not ax


def test_plot_task_returns_axes(hand) -> None:
    ax = plot_task(run_task(hand, "a", "sphere", "ecoflex-00-30", steps=2))
    assert ax.get_title().startswith("(a)")


def test_cones_are_drawn_about_the_pad_normals_with_half_angle_lambda(hand, rotated) -> None:
    ax = plot_plan(rotated, cones=True)
    wedges = [p for p in ax.patches if isinstance(p, Polygon) and len(p.get_xy()) in (3, 4)]
    wedges = [w for w in wedges if np.allclose(w.get_facecolor()[3], 0.25)]
    assert len(wedges) == 4  # two contacts, both sides of each double-sided cone
    q = rotated.final_q
    lam = resolve_contact("dragon-skin-30").friction_angle
    contacts = hand.contact_points(q)
    for k, f in enumerate(rotated.grasp.fingers):
        # independent path: the contact point and the pad normal from the Hand (Pinocchio FK)
        c = 1e3 * contacts[f][[0, 2]]
        n = hand.pad_normal(f, q)[[0, 2]]
        n = n / np.linalg.norm(n)
        for w in wedges[2 * k : 2 * k + 2]:
            xy = w.get_xy()[:3]
            np.testing.assert_allclose(xy[0], c, atol=1e-6)
            e1, e2 = xy[1] - c, xy[2] - c
            assert np.linalg.norm(e1) == pytest.approx(CONE_LENGTH_MM)
            assert math.acos(np.clip(e1 @ e2 / (np.linalg.norm(e1) * np.linalg.norm(e2)), -1, 1)) == pytest.approx(
                2 * lam, abs=1e-9
            )
            bisector = (e1 + e2) / np.linalg.norm(e1 + e2)
            assert abs(bisector @ n) == pytest.approx(1.0, abs=1e-9)


def test_the_holding_line_and_its_margin(hand, rotated) -> None:
    ax = plot_plan(rotated, cones=True)
    e = equilibrium(hand, rotated.final_q, "dragon-skin-30")
    (line,) = [ln for ln in ax.lines if "margin" in str(ln.get_label())]
    assert f"margin {math.degrees(float(e.margin)):+.2f}°" in line.get_label()
    assert line.get_linestyle() == "-"  # it holds: solid
    ends = np.column_stack(line.get_data())
    k = int(e.pair.best_line)
    np.testing.assert_allclose(ends, 1e3 * e.pair.lines[k][:, [0, 2]], atol=1e-9)
    assert not any("margin" in str(ln.get_label()) for ln in plot_plan(rotated).lines)
