"""What a Python user expects of the results: plain scalars, None on success, short reprs.

- ``GraspEquilibrium.holds`` / ``margin`` are ``bool`` / ``float`` for one configuration and
  arrays for a batch;
- ``Plan.reason`` is None on success, a one-line message otherwise;
- ``Plan.q`` is the trajectory ``(n_steps + 1, nq)``, its rows the FK-checked steps;
- ``repr`` of a plan, a step, a grasp is one short line;
- ``holds_throughout`` is False on a failed plan (documented: the unsolved steps are unknown).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from corpus import proto, start

import graspopt as go

MATERIAL = "ecoflex-00-30"


@pytest.fixture(scope="module")
def ok_plan() -> go.Plan:
    return go.plan(proto(), start(), go.Displacement(translation=(0.0, 0.0, 0.005)), MATERIAL)


@pytest.fixture(scope="module")
def failed_plan() -> go.Plan:
    """Up by 20 cm in 4 steps: the fingers run out of reach on the way."""
    return go.plan(proto(), start(), go.Displacement(translation=(0.0, 0.0, 0.2)), MATERIAL, steps=4)


@pytest.mark.parametrize("material", ["dragon-skin-30", "ecoflex-00-50", "ecoflex-00-30"])
def test_one_configuration_gives_python_scalars(material: str) -> None:
    eq = go.equilibrium(proto(), start().q, material)
    assert type(eq.holds) is bool and type(eq.margin) is float
    assert eq.holds is True and eq.margin == pytest.approx(go.resolve_contact(material).friction_angle, abs=1e-12)


def test_a_batch_gives_arrays_equal_to_the_single_answers() -> None:
    rng = np.random.default_rng(14)
    q = start().q + rng.normal(0.0, 0.05, (6, proto().nq))
    batch = go.equilibrium(proto(), q, MATERIAL)
    assert isinstance(batch.holds, np.ndarray) and batch.holds.shape == (6,) and batch.margin.shape == (6,)
    for k in range(6):
        one = go.equilibrium(proto(), q[k], MATERIAL)
        assert one.holds == bool(batch.holds[k]) and one.margin == pytest.approx(float(batch.margin[k]), abs=1e-15)


def test_a_successful_plan_has_no_reason_and_a_trajectory(ok_plan: go.Plan) -> None:
    assert ok_plan.ok and ok_plan.reason is None and ok_plan.failed_step is None
    q = ok_plan.q
    assert q.shape == (ok_plan.n_steps + 1, proto().nq)
    np.testing.assert_array_equal(q[0], start().q)
    for row, step in zip(q[1:], ok_plan.steps, strict=True):
        np.testing.assert_array_equal(row, step.q)
        contacts = proto().contact_points(row)  # FK of the trajectory meets every target
        assert max(np.linalg.norm(contacts[f] - step.targets[f]) for f in step.targets) < 1e-12
    assert ok_plan.holds_throughout is True


def test_a_failed_plan_says_why_and_does_not_claim_to_hold(failed_plan: go.Plan) -> None:
    assert failed_plan.status == "failed" and failed_plan.failed_step is not None
    assert isinstance(failed_plan.reason, str) and failed_plan.reason and "\n" not in failed_plan.reason
    assert failed_plan.holds_throughout is False
    assert failed_plan.q.shape == (len(failed_plan.steps) + 1, proto().nq)


@pytest.mark.parametrize("which", ["ok", "failed"])
def test_reprs_are_one_short_line(ok_plan: go.Plan, failed_plan: go.Plan, which: str) -> None:
    p = ok_plan if which == "ok" else failed_plan
    for obj in (p, start(), *(p.steps[:1])):
        text = repr(obj)
        assert "\n" not in text and len(text) < 300, text
    assert f"status={p.status!r}" in repr(p) and f"/{p.n_steps}" in repr(p)


def test_plan_repr_was_25000_characters_and_is_now_short(ok_plan: go.Plan) -> None:
    assert len(repr(ok_plan)) < 200
    assert math.isfinite(float(ok_plan.steps[-1].equilibrium.margin))
