"""The n >= 3 search of :mod:`graspopt.contact.wrench_many`: the compiled simplex against
HiGHS (the reference engine, ``backend="highs"``: the same LPs and search), and each leaf's
Crouzeix–Ferland–Schaible optimum against a bisection written here with HiGHS."""

from __future__ import annotations

import math

import numpy as np
import pytest

from graspopt import HandParameters, InvalidInput, Sphere, load_hand, resolve_contact
from graspopt.contact.fingertips import contact_frames
from graspopt.contact.frames import ContactFrame
from graspopt.contact.wrench import gravity_wrench, object_mass, wrench_equilibrium
from graspopt.planning.ring import ring_grasp

AGREE = 1e-9  # [rad] margins of the two engines (issue 11 §4; the search's tolerance is 1e-10)


def seeded_frames(source: str, n: int, count: int, seed: int) -> tuple[list[ContactFrame], np.ndarray]:
    """A batch of frames: a generated n-finger hand near its ring start, or the Allegro (index,
    middle, thumb [, ring]) uniform in its limits; and the gravity wrench of a 70 mm sphere."""
    rng = np.random.default_rng(seed)
    sphere = Sphere()
    if source == "generated":
        hand = load_hand(HandParameters(name=f"ring{n}", n_fingers=n))
        grasp = ring_grasp(hand, sphere)
        q = np.clip(grasp.q + rng.uniform(-0.15, 0.15, (count, hand.nq)), hand.lower, hand.upper)
        fingers, com = grasp.fingers, grasp.obj.com
    else:
        hand = load_hand("allegro-right")
        q = hand.lower + (hand.upper - hand.lower) * rng.random((count, hand.nq))
        fingers = ("index", "middle", "thumb", "ring")[:n]
        com = np.zeros(3)
    fr = contact_frames(hand, q, fingers)
    return [fr[f] for f in fingers], gravity_wrench(object_mass(sphere), com)


@pytest.mark.parametrize(
    ("source", "n", "loaded", "radius"),
    [
        ("generated", 3, False, None),
        ("generated", 3, True, None),
        ("generated", 4, False, None),
        ("generated", 4, True, None),
        ("allegro", 3, False, None),
        ("allegro", 4, True, None),
        ("generated", 3, True, 0.0),  # r = 0: rigid point contacts, one leaf
    ],
)
def test_compiled_engine_equals_highs(source: str, n: int, loaded: bool, radius: float | None) -> None:
    contact = resolve_contact("dragon-skin-30")
    r = contact.clearance_radius if radius is None else radius
    frames, w = seeded_frames(source, n, 4, seed=7 * n + loaded)
    load = w if loaded else None
    fast = wrench_equilibrium(frames, contact.friction_coefficient, r, load, backend="compiled")
    ref = wrench_equilibrium(frames, contact.friction_coefficient, r, load, backend="highs")
    np.testing.assert_allclose(fast.margin, ref.margin, atol=AGREE)
    clear = np.abs(ref.margin) > AGREE
    np.testing.assert_array_equal(fast.holds[clear], ref.holds[clear])
    np.testing.assert_array_equal(fast.holds, fast.margin >= 0.0)
    if loaded:  # the forces balance the weight within the grip wherever a solution exists
        some = fast.margin > fast.friction_angle - math.pi / 2 + 1e-9
        np.testing.assert_allclose(fast.forces.sum(axis=-2)[some], np.broadcast_to(-w[:3], (4, 3))[some], atol=1e-7)


def test_zero_margin_boundary_and_exact_leaves() -> None:
    """μ = tan θ* puts a grasp on the boundary: margin 0 to round-off from both engines; and a
    leaf's θ* equals a bisection of HiGHS feasibility LPs written here (to HiGHS's tolerance)."""
    frames, _ = seeded_frames("generated", 3, 1, seed=3)
    contact = resolve_contact("ecoflex-00-30")
    r = contact.clearance_radius
    first = wrench_equilibrium(frames, contact.friction_coefficient, r)
    theta = float(first.friction_angle[0] - first.margin[0])
    assert (first.corners[0] >= 0).all()  # a three-finger leaf, not a pair
    for backend in ("compiled", "highs", "auto"):
        edge = wrench_equilibrium(frames, math.tan(theta), r, backend=backend)
        assert abs(float(edge.margin[0])) < 1e-9
        assert bool(edge.holds[0]) == (float(edge.margin[0]) >= 0.0)
    # the reported leaf: bisection of the HiGHS feasibility LP at its fixed corners
    from graspopt.contact import wrench_many as wm

    pts = np.stack([f.interval_points(r)[0] for f in frames])  # (3, 4, 3)
    axes = np.stack([np.stack([f.normal[0], f.tangent1[0], f.tangent2[0]]) for f in frames], axis=1)
    g = (pts, axes, np.zeros(6), False, 1.0, wm._angles(24))
    sc = wm._scratch(3, 24)
    # the root LP's columns (fingertip i, corner q, edge j) at (4 i + q) 24 + j: the leaf's only
    keep = np.concatenate([(4 * i + k) * 24 + np.arange(24) for i, k in enumerate(first.corners[0])])
    lo, hi = 0.0, math.pi / 2 - 1e-9
    while hi - lo > 1e-10:
        mid = 0.5 * (lo + hi)
        rows, _ = wm._feasibility_lp(g, mid, sc)
        feasible, _, _ = wm._highs(np.ascontiguousarray(sc[0][:rows, keep]), sc[1][0][:rows].copy(), None)
        lo, hi = (lo, mid) if feasible else (mid, hi)
    # HiGHS accepts a primal violation of 1e-7: its bisection ends a little low (seen: 1e-8 rad)
    assert hi - 1e-10 <= theta <= hi + 5e-8


def test_coincident_contacts_and_bad_backend_are_refused() -> None:
    frames, _ = seeded_frames("generated", 3, 2, seed=1)
    same = [frames[0], frames[0], frames[1]]
    with pytest.raises(InvalidInput, match="coincident contacts"):
        wrench_equilibrium(same, 0.5, 0.002)
    with pytest.raises(InvalidInput, match="backend: expected one of auto, compiled, highs"):
        wrench_equilibrium(frames, 0.5, 0.002, backend="glpk")


def test_threads_agree() -> None:
    from concurrent.futures import ThreadPoolExecutor

    frames, w = seeded_frames("generated", 3, 3, seed=2)
    one = wrench_equilibrium(frames, 0.5, 0.002, w, backend="compiled")
    with ThreadPoolExecutor(3) as pool:
        outs = list(pool.map(lambda _: wrench_equilibrium(frames, 0.5, 0.002, w, backend="compiled"), range(3)))
    for out in outs:
        np.testing.assert_array_equal(out.margin, one.margin)
