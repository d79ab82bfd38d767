"""The fit/predict protocols of graspopt.planning.calibration (issue 13 §1)."""

from __future__ import annotations

import math

import pytest

from graspopt.contact.materials import resolve_contact
from graspopt.errors import InvalidInput
from graspopt.model.generator import PROTOTYPE
from graspopt.model.hand import load_hand
from graspopt.model.objects import Sphere
from graspopt.planning.calibration import (
    PASS_CRITERION,
    PROTOCOLS,
    SOFTNESS_ORDER,
    Protocol,
    fit_base_radius,
    half_width,
    run_protocol,
)
from graspopt.planning.continuation import continuation_domain
from graspopt.planning.start import initial_grasp

COARSE = math.radians(0.05)


def test_the_criterion_was_fixed_before_the_fit() -> None:
    # The tolerance is a constant of the module, not an output of a fit.
    assert PASS_CRITERION.tolerance == pytest.approx(math.radians(2.0))
    assert PASS_CRITERION.orderings


def test_fit_base_radius_recovers_a_known_hand() -> None:
    mu = {m: resolve_contact(m).friction_coefficient for m in SOFTNESS_ORDER}
    truth = 0.052
    hand = load_hand(PROTOTYPE.with_(base_radius=truth))
    grasp = initial_grasp(hand, Sphere(diameter=0.070))
    m = "ecoflex-00-50"
    target = half_width(continuation_domain(hand, grasp, m, "A", tolerance=COARSE / 5, include_sub=False).main)
    fitted = fit_base_radius(mu, [m], targets={m: target}, bounds=(0.045, 0.060), tolerance=COARSE / 5, resolution=2e-4)
    assert fitted == pytest.approx(truth, abs=1e-3)


def test_status_quo_fails_on_table_ii_by_the_reviewed_amount() -> None:
    r = run_protocol(PROTOCOLS[0], tolerance=COARSE)
    assert r.protocol.name == "status-quo" and not r.passed
    errors = {p.material: math.degrees(p.error) for p in r.predictions if p.quantity == "Table II"}
    # The review of issue 13: -9.1 / -9.6 / -11.5 deg by the continuation at 75 mm.
    assert errors == pytest.approx({"dragon-skin-30": -9.1, "ecoflex-00-50": -9.6, "ecoflex-00-30": -11.5}, abs=0.2)
    assert all(p.role == "fitted" for p in r.predictions if p.quantity == "Table I")
    assert max(abs(e) for e in r.residuals()) < 1e-6  # mu fitted to Table I by the formula
    assert "Table II" in r.verdict


def test_a_protocol_that_fails_to_fit_says_what_it_cannot_explain() -> None:
    r = run_protocol(Protocol("t2", "mu <- Table II at 75 mm", "table2"), tolerance=COARSE)
    assert not r.passed and "cannot explain Table II dragon-skin-30" in r.verdict
    assert r.folds[0].note and all(p.predicted is None for p in r.predictions)


def test_protocols_refuse_bad_definitions() -> None:
    with pytest.raises(InvalidInput, match="mu_from"):
        Protocol("x", "", "table3")
    with pytest.raises(InvalidInput, match="folds"):
        Protocol("x", "", "table1", (("ecoflex-00-99",),))
    with pytest.raises(InvalidInput, match="given"):
        Protocol("x", "", "table2", (("ecoflex-00-50",),))
    with pytest.raises(InvalidInput, match="materials"):
        fit_base_radius({}, [])
