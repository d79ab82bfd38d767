"""The θ1 domain by continuation, against the analytic domain where its assumptions hold."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from graspopt.contact.materials import Material, resolve_contact
from graspopt.errors import InvalidInput
from graspopt.model.generator import PROTOTYPE
from graspopt.model.hand import load_hand
from graspopt.model.objects import Sphere
from graspopt.planning.calibration import calibrate_friction, half_width
from graspopt.planning.continuation import continuation_domain
from graspopt.planning.domain import analytic_domain
from graspopt.planning.start import initial_grasp

from helpers import MATERIALS

TOL = math.radians(0.01)  # the bisection tolerance


@pytest.fixture(scope="module")
def prototype():
    hand = load_hand("prototype")
    return hand, initial_grasp(hand, Sphere(diameter=0.070))


@pytest.fixture(scope="module")
def on_axis():
    """Finger bases under the contacts: turning θ1 does not move the contact sideways."""
    hand = load_hand(PROTOTYPE.with_(base_radius=0.035))
    return hand, initial_grasp(hand, Sphere(diameter=0.070))


@pytest.mark.parametrize("material", ["dragon-skin-30", "ecoflex-00-30"])
def test_without_sideways_travel_and_clearance_continuation_equals_the_formula(on_axis, material) -> None:
    hand, grasp = on_axis
    point = replace(resolve_contact(material), clearance_radius=0.0)
    a = analytic_domain(hand, grasp, point, "A")
    c = continuation_domain(hand, grasp, point, "A")
    lam = point.friction_angle
    assert a.main == pytest.approx((-lam, lam), abs=1e-12) and a.sub == pytest.approx((-lam, lam), abs=1e-12)
    # The continuation returns the last angle that holds: within one tolerance below the edge.
    for got, want in ((c.main, a.main), (c.sub, a.sub)):
        assert got[0] == pytest.approx(want[0], abs=TOL) and got[1] == pytest.approx(want[1], abs=TOL)
    assert all(b.reason == "equilibrium" for b in c.main_ends + c.sub_ends)


def test_on_axis_with_clearance_the_formula_is_an_upper_bound_within_gamma0(on_axis) -> None:
    # With r > 0 the clearance box turns with the pad, tilting the corner lines the formula
    # holds fixed: the continuation can only be narrower, by less than γ0 = atan(2r/d).
    hand, grasp = on_axis
    for material in MATERIALS:
        contact = resolve_contact(material)
        a = analytic_domain(hand, grasp, contact, "A")
        c = continuation_domain(hand, grasp, contact, "A", include_sub=False)
        gamma0 = math.atan2(2 * contact.clearance_radius, 0.070)
        assert a.main[1] - gamma0 <= c.main[1] <= a.main[1] + TOL
        assert a.main[0] - TOL <= c.main[0] <= a.main[0] + gamma0


def test_prototype_domains_widen_with_softness_and_stay_inside_the_formula(prototype) -> None:
    hand, grasp = prototype
    widths = []
    for material in MATERIALS:
        c = continuation_domain(hand, grasp, material, "A")
        a = analytic_domain(hand, grasp, material, "A")
        assert c.main[0] == pytest.approx(-c.main[1], abs=TOL)  # the start is symmetric
        assert 0 < c.sub[1] <= c.main[1] < a.main[1]  # sideways travel narrows the domain
        widths.append(half_width(c.main))
    assert widths == sorted(widths) and widths[0] < widths[-1]


def test_the_contact_stays_on_the_sphere_with_beta_fixed_along_the_sweep(prototype) -> None:
    from graspopt.model.grasp import beta
    from graspopt.solvers.nlp import FingerProblem

    hand, grasp = prototype
    problem = FingerProblem(hand, grasp, "A")
    q = grasp.q
    for deg in (2.0, 6.0, 12.0):
        r = problem.solve(grasp.q[0] + math.radians(deg), q)
        assert r.success, r.message
        q = r.q
        c = hand.contact_points(q)["A"]
        assert float(np.linalg.norm(c - grasp.com)) == pytest.approx(0.035, abs=1e-9)
        assert beta(hand, "A", q, grasp.com) == pytest.approx(grasp.betas["A"], abs=1e-9)
        assert q[0] == pytest.approx(grasp.q[0] + math.radians(deg), abs=1e-12)


def test_the_finger_plane_leaving_the_sphere_ends_the_domain_as_a_solver_boundary(prototype) -> None:
    # With a huge μ the cones never fail: the domain ends where finger A's plane misses the
    # sphere, asin(R / base_radius), and says so.
    hand, grasp = prototype
    sticky = Material("very-sticky", friction_coefficient=5.0, clearance_radius=0.002)
    c = continuation_domain(hand, grasp, sticky, "A", include_sub=False)
    ceiling = math.asin(0.035 / PROTOTYPE.base_radius)
    assert c.main[1] == pytest.approx(ceiling, abs=2 * TOL)
    assert c.main_ends[1].reason == "solver" and c.sub is None and c.sub_ends is None


def test_calibration_recovers_a_known_mu(prototype) -> None:
    hand, grasp = prototype
    contact = resolve_contact("ecoflex-00-30")
    truth = replace(contact, friction_coefficient=0.42)
    measured = continuation_domain(hand, grasp, truth, "A", include_sub=False).main
    cal = calibrate_friction(hand, grasp, contact, measured, method="continuation")
    assert cal.friction_coefficient == pytest.approx(0.42, abs=2e-3)
    assert cal.predicted_half_width == pytest.approx(half_width(measured), abs=TOL)
    by_formula = calibrate_friction(
        hand, grasp, contact, analytic_domain(hand, grasp, truth, "A").main, method="analytic"
    )
    assert by_formula.friction_coefficient == pytest.approx(0.42, abs=1e-3)


def test_calibration_refuses_what_no_mu_predicts(prototype) -> None:
    hand, grasp = prototype
    with pytest.raises(InvalidInput, match=r"outside what mu in \[0.05, 3.0\] predicts"):
        calibrate_friction(hand, grasp, "dragon-skin-30", (-0.6, 0.6), method="continuation")
    with pytest.raises(InvalidInput, match="method: expected 'analytic' or 'continuation'"):
        calibrate_friction(hand, grasp, "dragon-skin-30", (-0.5, 0.5), method="guess")
    with pytest.raises(InvalidInput, match="measured: expected lo < hi"):
        calibrate_friction(hand, grasp, "dragon-skin-30", (0.5, -0.5), method="analytic")
