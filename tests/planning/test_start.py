"""The initial grasp and the fixed-β constraint, checked by Pinocchio FK computed here."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspopt.errors import GraspoptError, InvalidInput, UnsupportedFingerStructure
from graspopt.model.grasp import beta, distal_angle_keeping_beta
from graspopt.model.objects import Cube, Sphere
from graspopt.planning.start import initial_grasp
from graspopt.solvers.closed_form import closed_form

from helpers import beta_by_fk, fk, rodrigues

SETTINGS = settings(derandomize=True, max_examples=40, deadline=None)


@pytest.fixture(scope="module", params=["sphere", "cube"])
def start(request, starts):
    return starts[request.param]


# ----------------------------------------------------------------------------- the paper's start
def test_paper_start_distal_phalanges_parallel_along_z(hand, start) -> None:
    for f in start.fingers:
        _, d, _ = fk(hand, f, start.q)
        np.testing.assert_allclose(d, [0.0, 0.0, 1.0], atol=1e-12)
        assert hand.distal_angle(f, start.q) == pytest.approx(math.pi / 2, abs=1e-12)


def test_paper_start_com_midway_and_contacts_on_the_surface(hand, start) -> None:
    ca, _, _ = fk(hand, "A", start.q)
    cb, _, _ = fk(hand, "B", start.q)
    np.testing.assert_allclose(start.com, 0.5 * (ca + cb), atol=1e-12)
    # on the surface: 35 mm from the COM, on opposite faces/ends of a diameter along x
    np.testing.assert_allclose(cb - ca, [0.070, 0.0, 0.0], atol=1e-12)
    assert np.all(np.abs(start.obj.surface_distance(np.array([ca, cb]))) < 1e-12)
    np.testing.assert_allclose(start.contacts["A"], ca, atol=1e-15)
    np.testing.assert_allclose(start.contacts["B"], cb, atol=1e-15)
    # the COM lies above the midpoint of the finger bases (x = y = 0 on the prototype)
    np.testing.assert_allclose(start.com[:2], [0.0, 0.0], atol=1e-12)
    assert start.com[2] > 0.0
    assert hand.within_limits(start.q).all()


def test_paper_start_beta_is_minus_half_pi(hand, start) -> None:
    """The pad normal n points at the COM (u ∥ n), and n is d turned by −π/2 in-plane: β = −π/2."""
    for f in start.fingers:
        c, d, a = fk(hand, f, start.q)
        n = np.cross(a, d)
        u = start.com - c
        np.testing.assert_allclose(u / np.linalg.norm(u), n, atol=1e-12)
        assert start.betas[f] == pytest.approx(-math.pi / 2, abs=1e-12)
        assert beta_by_fk(hand, f, start.q, start.com) == pytest.approx(-math.pi / 2, abs=1e-12)
        assert beta(hand, f, start.q, start.com) == pytest.approx(start.betas[f], abs=0.0)


def test_paper_start_with_a_given_height(hand) -> None:
    g = initial_grasp(hand, Sphere(), height=0.09)
    np.testing.assert_allclose(g.com, [0.0, 0.0, 0.09], atol=1e-12)
    assert np.all(np.abs(g.obj.surface_distance(np.array([g.contacts["A"], g.contacts["B"]]))) < 1e-12)


def test_default_object_is_the_paper_sphere(hand) -> None:
    g = initial_grasp(hand)
    assert isinstance(g.obj, Sphere) and g.obj.diameter == 0.070


# ----------------------------------------------------------------------------- keeping β
small_t = st.floats(-0.008, 0.008)
small_w = st.floats(-0.15, 0.15)


@SETTINGS
@given(t=st.tuples(small_t, small_t, small_t), w=st.tuples(small_w, small_w, small_w), cube=st.booleans())
def test_distal_angle_keeping_beta_keeps_beta_by_fk(hand, starts, t, w, cube) -> None:
    g = starts["cube" if cube else "sphere"]
    t, w = np.array(t), np.array(w)
    R = rodrigues(w)
    com2 = g.com + t
    for f in g.fingers:
        c2 = g.com + R @ (g.contacts[f] - g.com) + t
        omega = distal_angle_keeping_beta(hand, f, c2, com2, g.betas[f])
        q = closed_form(hand, f, c2, omega, q_near=g.q).solution.apply(hand, g.q)
        c, _, _ = fk(hand, f, q)
        np.testing.assert_allclose(c, c2, atol=1e-12)
        assert beta_by_fk(hand, f, q, com2) == pytest.approx(g.betas[f], abs=1e-12)
        assert hand.distal_angle(f, q) == pytest.approx(omega, abs=1e-12)


@SETTINGS
@given(t=st.tuples(small_t, small_t, small_t))
def test_translations_keep_omega(hand, starts, t) -> None:
    """A translation gives α = 0 (model.md): ω2 = ω1 = π/2 at the paper's start."""
    g = starts["sphere"]
    t = np.array(t)
    for f in g.fingers:
        omega = distal_angle_keeping_beta(hand, f, g.contacts[f] + t, g.com + t, g.betas[f])
        assert omega == pytest.approx(math.pi / 2, abs=1e-12)


@pytest.mark.parametrize("theta", [-0.26, -0.05, 0.1, math.radians(15)])
def test_rotation_about_y_turns_omega_by_the_rotation(hand, starts, theta) -> None:
    """Pure rotation about +y: ω2 = ω1 + α with α the rotation about the in-plane normal e_x × e_z.

    Finger A's plane has e_x = +x, e_z = +z, so e_x × e_z = −y and α = −θ; finger B faces
    −x, e_x × e_z = +y and α = +θ. α is also measured here directly as the signed angle
    from (m1 − c1) to (m2 − c2) in the XZ plane.
    """
    g = starts["sphere"]
    R = rodrigues(np.array([0.0, theta, 0.0]))
    for f, sign in (("A", -1.0), ("B", 1.0)):
        c2 = g.com + R @ (g.contacts[f] - g.com)
        omega = distal_angle_keeping_beta(hand, f, c2, g.com, g.betas[f])
        e_x, _, e_z = hand.finger_axes(f, g.q)
        u1, u2 = g.com - g.contacts[f], g.com - c2
        alpha = math.atan2(float(u2 @ e_z), float(u2 @ e_x)) - math.atan2(float(u1 @ e_z), float(u1 @ e_x))
        assert alpha == pytest.approx(sign * theta, abs=1e-12)
        assert omega - math.pi / 2 == pytest.approx(sign * theta, abs=1e-12)


# ----------------------------------------------------------------------------- user configurations
def test_user_q_on_the_surface_is_accepted(hand) -> None:
    g0 = initial_grasp(hand, Sphere())
    g = initial_grasp(hand, Sphere(com=g0.com), q=g0.q)
    np.testing.assert_array_equal(g.q, g0.q)
    assert g.betas["A"] == pytest.approx(-math.pi / 2, abs=1e-12)


def test_user_q_off_the_surface_raises(hand) -> None:
    g0 = initial_grasp(hand, Sphere())
    with pytest.raises(InvalidInput, match=r"finger 'A': contact is \+2\.000 mm from the sphere 66 mm's surface"):
        initial_grasp(hand, Sphere(diameter=0.066, com=g0.com), q=g0.q)
    with pytest.raises(InvalidInput, match=r"contact is -1\.000 mm from the cube 72 mm's surface"):
        initial_grasp(hand, Cube(size=0.072, com=g0.com), q=g0.q)
    with pytest.raises(InvalidInput, match=r"q: expected shape \(8,\)"):
        initial_grasp(hand, Sphere(), q=np.zeros(3))
    with pytest.raises(
        InvalidInput, match=r"fingers: expected distinct fingers, got 'A' more than once in \['A', 'A'\]"
    ):
        initial_grasp(hand, Sphere(com=g0.com), q=g0.q, fingers=("A", "A"))
    with pytest.raises(KeyError, match=r"finger 'Z' not found; available: A, B"):
        initial_grasp(hand, Sphere(com=g0.com), q=g0.q, fingers=("A", "Z"))


def test_user_q_on_allegro_index_and_thumb(allegro) -> None:
    q = allegro.neutral()
    c = allegro.contact_points(q)
    mid = 0.5 * (c["index"] + c["thumb"])
    d = float(np.linalg.norm(c["index"] - c["thumb"]))
    g = initial_grasp(allegro, Sphere(diameter=d, com=mid), q=q, fingers=("index", "thumb"))
    assert g.fingers == ("index", "thumb")
    assert set(g.betas) == {"index", "thumb"}
    assert all(math.isfinite(b) for b in g.betas.values())


def test_paper_start_on_allegro_is_refused(allegro) -> None:
    with pytest.raises(UnsupportedFingerStructure, match=r"finger 'middle'.*does not face finger 'index'"):
        initial_grasp(allegro, Sphere(), fingers=("index", "middle"), synthesis=False)
    with pytest.raises(UnsupportedFingerStructure, match=r"finger 'thumb'"):
        initial_grasp(allegro, Sphere(), fingers=("index", "thumb"), synthesis=False)
    with pytest.raises(InvalidInput, match=r"the paper's start needs two fingers, got 4 .*give q"):
        initial_grasp(allegro, Sphere(), synthesis=False)


def test_without_the_papers_start_the_grasp_is_synthesised_and_the_prototype_keeps_its_start(allegro, hand) -> None:
    from graspopt.planning.synthesis import synthesize_grasp

    g = initial_grasp(allegro, Sphere(diameter=0.060), fingers=("index", "thumb"), material="dragon-skin-30")
    direct = synthesize_grasp(allegro, Sphere(diameter=0.060), "dragon-skin-30", fingers=("index", "thumb"))
    assert g.synthesis is not None and np.array_equal(g.q, direct.q) and np.array_equal(g.com, direct.com)
    paper = initial_grasp(hand, Sphere(), synthesis=False)
    kept = initial_grasp(hand, Sphere(), material="dragon-skin-30")
    assert kept.synthesis is None and np.array_equal(kept.q, paper.q) and np.array_equal(kept.com, paper.com)


def test_distal_angle_keeping_beta_on_both_reach_branches(hand) -> None:
    """Any target and COM, both θ1 branches (reach −1: θ1 + π), limits ignored: FK gives β back."""
    rng = np.random.default_rng(20240605)
    checked = {1: 0, -1: 0}
    for _ in range(150):
        c = np.array([rng.uniform(-0.12, -0.03), rng.uniform(-0.04, 0.04), rng.uniform(0.05, 0.15)])
        com = c + rng.uniform(-0.05, 0.05, 3)
        b1 = float(rng.uniform(-2.5, 2.5))
        for reach in (1, -1):
            omega = distal_angle_keeping_beta(hand, "A", c, com, b1, reach)
            try:
                branches = closed_form(hand, "A", c, omega, respect_limits=False).branches
            except GraspoptError:  # out of reach for this ω
                continue
            for sol in (s for s in branches if s.reach == reach):
                q = sol.apply(hand, hand.neutral())
                got, _, _ = fk(hand, "A", q)
                np.testing.assert_allclose(got, c, atol=1e-12)
                assert math.remainder(beta_by_fk(hand, "A", q, com) - b1, 2 * math.pi) == pytest.approx(0.0, abs=1e-12)
                checked[reach] += 1
    assert checked[1] > 50 and checked[-1] > 50
