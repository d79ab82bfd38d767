"""Hostile numbers: far angles, far points, NaN and negative tolerances, unit slips, step counts.

The answers are checked on an independent path: a far ω against libm's ``sin``/``cos`` of the
very same double (which reduce their argument exactly) and forward kinematics of the returned
joints; a refusal by its error class and a message naming the argument.
"""

from __future__ import annotations

import math
import random

import numpy as np
import pytest
from corpus import proto, refused, start, within

import graspopt as go
from graspopt.errors import InvalidInput
from graspopt.model.grasp import grasp_from_configuration

SEED = 14
#: graspopt.planning.planner.MAX_STEPS, written out so that the corpus also runs (and fails
#: case by case) on a graspopt that does not have it.
MAX_STEPS = 100_000


# ----------------------------------------------------------------------------- ω modulo 2π
def _far_angles() -> list[float]:
    rng = random.Random(SEED)
    out = []
    for exponent in (1, 3, 6, 9, 12, 16, 20, 50, 100, 300):
        for _ in range(3):
            out.append(rng.uniform(-1.0, 1.0) + 2.0 * math.pi * rng.choice((-1, 1)) * 10.0**exponent)
    return out


FAR = _far_angles()


@pytest.mark.parametrize("angle", FAR)
def test_reduce_angle_agrees_with_libm(angle: float) -> None:
    """libm's sin/cos reduce exactly (Payne–Hanek): the reduced angle has the same sin and cos."""
    from graspopt.checks import reduce_angle

    r = reduce_angle(angle)
    assert -math.pi <= r <= math.pi
    assert math.sin(r) == pytest.approx(math.sin(angle), abs=4e-16)
    assert math.cos(r) == pytest.approx(math.cos(angle), abs=4e-16)


def _configuration_with_distal_angle(target: float) -> np.ndarray:
    """The start with finger A's θ4 turned so that its distal angle (by FK) is ``target``.

    ω is θ2 + θ3 + θ4 up to a constant and a sign, so two Newton steps on θ4 land on it.
    """
    hand, q = proto(), start().q.copy()
    i = hand.finger("A").q_indices[3]
    for _ in range(3):
        now = hand.distal_angle("A", q)
        q[i] += 1e-6
        slope = math.remainder(hand.distal_angle("A", q) - now, 2 * math.pi) / 1e-6
        q[i] -= 1e-6
        q[i] -= math.remainder(now - target, 2 * math.pi) / slope
    return q


def _far_cases() -> list[tuple[float, float]]:
    rng = random.Random(SEED)
    return [(k, rng.uniform(-1.0, 1.0)) for k in (1e9, 1e12, 1e16, 1e20, 1e100) for _ in range(3)]


@pytest.mark.parametrize(("k", "omega"), _far_cases())
def test_closed_form_with_omega_plus_2pi_k_meets_the_target(k: float, omega: float) -> None:
    """The issue's cases: ω + 2π·k missed by 1.4e-10 m (10^9) … 1.8 mm (10^16), or raised (10^20).

    The double ``x = ω + 2π·k`` stands for the angle libm's exact reduction gives; the target
    is put where a configuration of that distal angle has its contact (FK), and the answer for
    ``x`` must reach it (FK) with that distal angle.
    """
    hand = proto()
    x = omega + 2.0 * math.pi * k
    meant = math.atan2(math.sin(x), math.cos(x))  # libm: an independent exact reduction
    q_star = _configuration_with_distal_angle(meant)
    point = hand.contact_points(q_star)["A"]
    res = go.closed_form(hand, "A", point, x, q_near=q_star, respect_limits=False)
    q = res.solution.apply(hand, q_star)
    assert np.linalg.norm(hand.contact_points(q)["A"] - point) < 1e-12  # FK, not the formula
    reached = hand.distal_angle("A", q)
    assert math.sin(reached) == pytest.approx(math.sin(x), abs=1e-12)
    assert math.cos(reached) == pytest.approx(math.cos(x), abs=1e-12)
    assert res.omega == pytest.approx(meant, abs=1e-15)


def test_closed_form_batch_reduces_far_omegas_too() -> None:
    hand = proto()
    xs = [w + 2.0 * math.pi * k for k, w in _far_cases()]
    stars = [_configuration_with_distal_angle(math.atan2(math.sin(x), math.cos(x))) for x in xs]
    points = np.array([hand.contact_points(q)["A"] for q in stars])
    batch = go.closed_form_batch(hand, "A", points, np.array(xs), q_near=np.array(stars), respect_limits=False)
    assert batch.reachable.all()
    for q_f, x, q_star, point in zip(batch.q, xs, stars, points, strict=True):
        q = q_star.copy()
        q[list(hand.finger("A").q_indices)] = q_f
        assert np.linalg.norm(hand.contact_points(q)["A"] - point) < 1e-12
        assert math.sin(hand.distal_angle("A", q)) == pytest.approx(math.sin(x), abs=1e-12)


# ----------------------------------------------------------------------------- far points
@pytest.mark.parametrize("x", [1.0e6 * 1.0001, 1.3e154, -1.3e154, 1e300, -1.7e308])
def test_a_target_beyond_max_coordinate_is_refused(x: float) -> None:
    """A coordinate of 1.3e154 m made the distance outside the workspace inf."""
    hand = proto()
    refused(lambda: go.closed_form(hand, "A", [x, 0.0, 0.1], 0.3), InvalidInput, "point", "MAX_COORDINATE")
    refused(lambda: go.closed_form_batch(hand, "A", [[0.0, x, 0.1]], [0.3]), InvalidInput, "point")


@pytest.mark.parametrize("x", [2.0, 1e3, 9.9e5])
def test_a_far_but_bounded_target_is_unreachable_with_a_finite_distance(x: float) -> None:
    with pytest.raises(go.UnreachableTarget) as info:
        go.closed_form(proto(), "A", [x, 0.0, 0.1], 0.3)
    assert math.isfinite(info.value.distance) and info.value.distance > 0.5 * x
    batch = go.closed_form_batch(proto(), "A", [[x, 0.0, 0.1]], [0.3])
    assert not batch.reachable[0] and math.isfinite(batch.distance[0])


# ----------------------------------------------------------------------------- tolerances
@pytest.mark.parametrize("bad", [math.nan, -1e-6, -math.inf, math.inf, "1e-6", None])
def test_contact_tolerance_must_be_a_finite_value_ge_0(bad: object) -> None:
    """A NaN tolerance accepted a contact 26 mm off the surface (every comparison is False)."""
    hand, g = proto(), start()
    off = g.obj.moved_to(g.com + np.array([0.0, 0.0, 0.026]))
    refused(lambda: grasp_from_configuration(hand, off, g.q, contact_tolerance=bad), InvalidInput, "contact_tolerance")
    refused(lambda: go.initial_grasp(hand, off, q=g.q, contact_tolerance=bad), InvalidInput, "contact_tolerance")


def test_a_contact_off_the_surface_is_still_refused_with_a_large_tolerance_unmet() -> None:
    hand, g = proto(), start()
    off = g.obj.moved_to(g.com + np.array([0.0, 0.0, 0.026]))
    refused(lambda: go.initial_grasp(hand, off, q=g.q, contact_tolerance=1e-3), InvalidInput, "surface")


@pytest.mark.parametrize("argument", ["tolerance", "max_angle", "step"])
@pytest.mark.parametrize("bad", [math.nan, -0.01, 0.0, math.inf])
def test_continuation_parameters_must_be_positive(argument: str, bad: float) -> None:
    """A NaN or negative tolerance or max_angle gave a domain of [0, 0]."""
    call = lambda: go.continuation_domain(proto(), start(), "ecoflex-00-30", "A", **{argument: bad})  # noqa: E731
    refused(lambda: within(5.0, call), InvalidInput, argument)


def test_max_angle_beyond_pi_is_refused() -> None:
    refused(
        lambda: go.continuation_domain(proto(), start(), "ecoflex-00-30", "A", max_angle=4.0), InvalidInput, "max_angle"
    )


@pytest.mark.parametrize("offset", [0.0, 1e-12, 5e-10])
def test_beta_with_the_com_at_the_contact_raises(offset: float) -> None:
    """β, the angle of the contact-to-COM vector, is undefined when the COM is at the contact."""
    g = start()
    com = g.contacts["A"] + np.array([offset, 0.0, 0.0])
    refused(lambda: go.beta(proto(), "A", g.q, com), InvalidInput, "com", "undefined")


def test_beta_a_millimetre_away_is_defined() -> None:
    g = start()
    assert math.isfinite(go.beta(proto(), "A", g.q, g.contacts["A"] + np.array([0.0, 0.0, 1e-3])))


# ----------------------------------------------------------------------------- steps
@pytest.mark.parametrize("steps", [MAX_STEPS + 1, 10**9, 10**18, 2**63, 10**100])
def test_steps_over_the_maximum_are_refused_naming_it(steps: int) -> None:
    """--steps 1000000000 would have taken hours and 6.6 TB."""
    d = go.Displacement(translation=(0.0, 0.0, 0.002))
    refused(
        lambda: within(2.0, lambda: go.plan(proto(), start(), d, "ecoflex-00-30", steps=steps)),
        InvalidInput,
        "steps",
        "MAX_STEPS",
    )


@pytest.mark.parametrize("angle", [2.0 * math.pi * 1e3, 1e9, 1e20])
def test_a_displacement_needing_too_many_default_steps_is_refused(angle: float) -> None:
    d = go.Displacement(rotation_vector=(0.0, 0.0, angle))  # about z: not the contact line (x)
    refused(lambda: within(2.0, lambda: go.plan(proto(), start(), d, "ecoflex-00-30")), InvalidInput, "MAX_STEPS")


def test_the_memory_estimate_is_checked_before_planning() -> None:
    """A hand of many fingers reaches the memory bound before MAX_STEPS."""
    from graspopt.planning.planner import MAX_PLAN_BYTES, estimated_bytes

    assert MAX_STEPS == go.planning.planner.MAX_STEPS
    assert estimated_bytes(MAX_STEPS, 2, 8) <= MAX_PLAN_BYTES  # the prototype: only MAX_STEPS binds
    assert estimated_bytes(MAX_STEPS, 5, 20) > MAX_PLAN_BYTES
    assert estimated_bytes(400, 2, 8) / 400 == pytest.approx(6300, rel=0.1)  # tracemalloc: 6.3 kB a step


def test_the_largest_step_count_is_accepted() -> None:
    """MAX_STEPS itself is allowed (checked without planning: a tiny motion, steps at the bound)."""
    from graspopt.planning.planner import _check_steps

    assert _check_steps(MAX_STEPS, go.Displacement(), 2, 8) == MAX_STEPS


# ----------------------------------------------------------------------------- unit slips
@pytest.mark.parametrize(
    ("kind", "value", "meant"), [("diameter", 70, "0.070"), ("size", 50, "0.050"), ("diameter", 1000.0, "1.000")]
)
def test_an_object_in_millimetres_suggests_metres(kind: str, value: float, meant: str) -> None:
    cls = go.Sphere if kind == "diameter" else go.Cube
    refused(lambda: cls(**{kind: value}), InvalidInput, kind, f"did you mean {meant} m")


@pytest.mark.parametrize(
    ("t", "meant"), [((20.0, 0.0, 0.0), "0.020"), ((0.0, 0.0, -15.0), "0.015"), ((3.0, 4.0, 0.0), "0.005")]
)
def test_a_displacement_in_millimetres_suggests_metres(t: tuple[float, float, float], meant: str) -> None:
    refused(
        lambda: go.Displacement(translation=t),
        InvalidInput,
        "translation",
        f"did you mean {meant} m",
        "MAX_TRANSLATION",
    )


def test_sizes_at_the_limits_are_accepted() -> None:
    assert go.Sphere(diameter=go.model.objects.MAX_OBJECT_SIZE).diameter == 1.0
    assert np.linalg.norm(go.Displacement(translation=(0.6, 0.8, 0.0)).translation) == pytest.approx(1.0)
