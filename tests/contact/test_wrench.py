"""The n-finger, external-wrench equilibrium of :mod:`graspopt.contact.wrench`.

Checked against independent paths: the paper's 16-line test (two fingers, no load) on 10^5
seeded grasps; an LP written here with scipy's ``linprog`` on the force components (H-form
pyramids, inscribed and circumscribed, so that it brackets the round-cone answer) for rigid
point contacts (r = 0); the rigid Coulomb statics of two tilted pads holding a weight; and the
invariances of the model (rigid motion, relabelling, μ and mass monotone) with hypothesis.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from graspopt import HandParameters, InvalidInput, Sphere, equilibrium, initial_grasp, load_hand, resolve_contact
from graspopt.contact.cones import pair_equilibrium
from graspopt.contact.fingertips import contact_frames
from graspopt.contact.frames import ContactFrame
from graspopt.contact.materials import DEFAULT_OBJECT_MASS, STANDARD_GRAVITY
from graspopt.contact.wrench import (
    WrenchEquilibrium,
    as_wrench,
    gravity_wrench,
    margin_floor,
    object_mass,
    wrench_equilibrium,
)
from graspopt.planning.ring import ring_grasp

FAST = settings(derandomize=True, max_examples=25, deadline=None)
MIXED = settings(derandomize=True, max_examples=12, deadline=None)
SLOW = settings(derandomize=True, max_examples=4, deadline=None)
POLY = 0.004  # [rad] the 24-edge pyramid's margin error at θ <= 45°, plus the bisection tolerance


# -- helpers -----------------------------------------------------------------------------------
def frame(point, normal, twist: float = 0.0) -> ContactFrame:  # noqa: ANN001
    """A contact frame at ``point`` with unit ``normal``; t1 turned by ``twist`` about n."""
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    a = np.array([0.0, 0.0, 1.0]) if abs(n[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    t1 = np.cross(n, a)
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    t1 = math.cos(twist) * t1 + math.sin(twist) * t2
    return ContactFrame(point, n, t1)


def ring_frames(rng: np.random.Generator, n: int, tilt: float) -> list[ContactFrame]:
    """n contacts near a great circle of a 35 mm sphere about the origin, spread around it
    with jitter, normals inwards tilted by up to about ``tilt``."""
    e1, e2 = np.linalg.qr(rng.normal(size=(3, 2)))[0].T
    out = []
    for k in range(n):
        phi = 2 * math.pi * k / n + rng.uniform(-0.4, 0.4)
        d = math.cos(phi) * e1 + math.sin(phi) * e2 + rng.uniform(-0.2, 0.2, 3)
        d /= np.linalg.norm(d)
        normal = -d + tilt * rng.uniform(-1, 1, 3)
        out.append(frame(0.035 * d, normal, rng.uniform(0, math.pi)))
    return out


def rotation(axis, angle: float) -> np.ndarray:  # noqa: ANN001
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * kx + (1 - math.cos(angle)) * kx @ kx


def moved(frames: list[ContactFrame], rot: np.ndarray, t: np.ndarray) -> list[ContactFrame]:
    return [ContactFrame(rot @ f.point + t, rot @ f.normal, rot @ f.tangent1) for f in frames]


def moved_wrench(w: np.ndarray, rot: np.ndarray, t: np.ndarray) -> np.ndarray:
    force = rot @ w[:3]
    return np.concatenate([force, rot @ w[3:] + np.cross(t, force)])


def lp_theta(frames: list[ContactFrame], wrench: np.ndarray | None, grip: float, edges: int, outer: bool) -> float:
    """θ* of rigid point contacts (r = 0) by bisection on an LP in the force components.

    Variables: the 3n force components. Cone i as an H-form pyramid of ``edges`` facets,
    ``e_j · f <= k tan θ (n · f)``: inscribed (k = cos(π/edges), facets between the
    generators) or circumscribed (k = 1). Equilibrium rows about the origin; scale
    ``Σ n · f = 1`` without a wrench, ``n · f <= grip`` with one.
    """
    n = len(frames)

    def feasible(theta: float) -> bool:
        k = 1.0 if outer else math.cos(math.pi / edges)
        rows, rhs = [], []
        for i, f in enumerate(frames):
            for j in range(edges):
                phi = 2 * math.pi * (j + 0.5) / edges
                e = math.cos(phi) * f.tangent1 + math.sin(phi) * f.tangent2
                row = np.zeros(3 * n)
                row[3 * i : 3 * i + 3] = e - k * math.tan(theta) * f.normal
                rows.append(row)
                rhs.append(0.0)
            row = np.zeros(3 * n)
            row[3 * i : 3 * i + 3] = -f.normal  # pushes in
            rows.append(row)
            rhs.append(0.0)
            if wrench is not None:
                rows.append(-row)
                rhs.append(grip)
        eq = np.zeros((6, 3 * n))
        for i, f in enumerate(frames):
            eq[:3, 3 * i : 3 * i + 3] = np.eye(3)
            p = f.point
            eq[3:, 3 * i : 3 * i + 3] = np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
        beq = -np.asarray(wrench) if wrench is not None else np.zeros(6)
        if wrench is None:
            norm = np.concatenate([f.normal for f in frames])[None]
            eq, beq = np.vstack([eq, norm]), np.append(beq, 1.0)
        res = linprog(np.zeros(3 * n), A_ub=np.array(rows), b_ub=rhs, A_eq=eq, b_eq=beq, bounds=(None, None))
        return res.status == 0

    lo, hi = 0.0, math.pi / 2 - 1e-9
    if not feasible(hi):
        return math.pi / 2
    if feasible(0.0):
        return 0.0
    while hi - lo > 1e-5:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if feasible(mid) else (mid, hi)
    return hi


def tilted_pads(psi: float, r: float = 0.0, radius: float = 0.035) -> list[ContactFrame]:
    """Fig. 9's geometry: two pads on a sphere at the origin, normals tilted down by ψ."""
    na = np.array([math.cos(psi), 0.0, -math.sin(psi)])
    nb = np.array([-math.cos(psi), 0.0, -math.sin(psi)])
    return [frame(-radius * na, na), frame(-radius * nb, nb)]


# -- n = 2, no load: the paper's 16-line test ----------------------------------------------------
def facing(pair) -> np.ndarray:  # noqa: ANN001
    """Grasps whose pads face opposite ways along every line: (u · n_A)(u · n_B) <= 0."""
    d = pair.differences
    ua = np.einsum("...kc,...c->...k", d, pair.normal_a)
    ub = np.einsum("...kc,...c->...k", d, pair.normal_b)
    return (ua * ub <= 0).all(axis=-1), ua * ub > 0


@pytest.mark.parametrize(
    ("source", "fingers", "material"),
    [("prototype", ("A", "B"), "dragon-skin-30"), ("allegro-right", ("index", "thumb"), "ecoflex-00-30")],
)
def test_two_fingers_equal_the_sixteen_lines_on_1e5_grasps(source: str, fingers: tuple, material: str) -> None:
    """5·10^4 seeded grasps per hand (10^5 in all): the prototype near the paper's start,
    the Allegro anywhere in its joint limits."""
    hand = load_hand(source)
    rng = np.random.default_rng(20261216)
    if source == "prototype":
        q = initial_grasp(hand, Sphere()).q + rng.uniform(-0.3, 0.3, (50_000, hand.nq))
    else:
        q = rng.uniform(hand.lower, hand.upper, (50_000, hand.nq))
    c = resolve_contact(material)
    fr = contact_frames(hand, q, fingers)
    a, b = (fr[f] for f in fingers)
    paper = pair_equilibrium(a, b, c.friction_coefficient, c.clearance_radius)
    mine = wrench_equilibrium([a, b], c.friction_coefficient, c.clearance_radius)
    face, pulls = facing(paper)
    assert face.sum() >= (49_000 if source == "prototype" else 20_000)
    assert 0.05 < paper.holds[face].mean() < 0.95  # both verdicts are well represented
    np.testing.assert_array_equal(mine.holds[face], paper.holds[face])
    np.testing.assert_allclose(mine.margin[face], paper.margin[face], rtol=0, atol=1e-9)
    # elsewhere the one-sided cones are stricter: the 16-line test also accepts a "squeeze"
    # that pulls on both pads, and that is the only difference
    assert np.all(mine.margin <= paper.margin + 1e-12)
    assert not np.any(mine.holds & ~paper.holds)
    differ = paper.holds & ~mine.holds
    assert np.all((~paper.holding[differ]) | pulls[differ])


def test_dispatch_keeps_the_two_finger_path() -> None:
    hand = load_hand()
    q = initial_grasp(hand, Sphere()).q
    plain = equilibrium(hand, q, "ecoflex-00-50")
    assert plain.wrench is None
    loaded = equilibrium(hand, q, "ecoflex-00-50", wrench="gravity")
    assert isinstance(loaded.wrench, WrenchEquilibrium) and loaded.wrench.method == "closed-form"
    assert loaded.margin < plain.margin  # the weight costs friction
    np.testing.assert_allclose(loaded.wrench.forces.sum(axis=0), [0, 0, DEFAULT_OBJECT_MASS * STANDARD_GRAVITY])


# -- r = 0: classic rigid point-contact equilibrium against an LP written here ---------------------
@pytest.mark.parametrize("n", [2, 3])
def test_rigid_point_contacts_match_an_independent_lp(n: int) -> None:
    rng = np.random.default_rng(11 + n)
    cases = 10 if n == 2 else 4
    lam = math.atan(0.6)
    seen = set()
    for k in range(cases):
        frames = ring_frames(rng, n, tilt=0.8 if n == 2 else 0.6)
        w = None if k % 2 == 0 else gravity_wrench(0.05, [0.0, 0.0, 0.0])
        res = wrench_equilibrium(frames, 0.6, 0.0, w, grip_force=2.0)
        inner = lp_theta(frames, w, 2.0, 64, outer=False)
        outer = lp_theta(frames, w, 2.0, 64, outer=True)
        theta = lam - float(res.margin)
        assert outer - 1e-5 <= theta  # never better than the round cones allow
        bound = inner + (0.0 if n == 2 else POLY)
        assert theta <= bound + 1e-5 or (inner == math.pi / 2 and theta == math.pi / 2)
        if lam < outer - 1e-6 or lam > bound + 1e-6:  # the verdict is clear of the brackets
            assert bool(res.holds) == (lam >= outer)
            seen.add(bool(res.holds))
    assert seen == {True, False}


# -- gravity against Coulomb statics --------------------------------------------------------------
@pytest.mark.parametrize("mu", [0.54, 0.6, 0.68])
def test_tilted_pads_drop_where_coulomb_says(mu: float) -> None:
    """Two pads tilted down by ψ pressing with N hold the weight while 2 N (μ cos ψ − sin ψ) >= m g."""
    mass, grip = 0.2227, 4.0
    need = mass * STANDARD_GRAVITY / (2 * grip)
    # the analytic loss: μ cos ψ − sin ψ = need  <=>  sin(λ − ψ) = need cos λ
    lam = math.atan(mu)
    psi_loss = lam - math.asin(need * math.cos(lam))
    w = gravity_wrench(mass, [0.0, 0.0, 0.0])
    for psi, expect in ((psi_loss - 1e-6, True), (psi_loss + 1e-6, False)):
        res = wrench_equilibrium(tilted_pads(psi), mu, 0.0, w, grip_force=grip)
        assert bool(res.holds) is expect
        assert abs(float(res.margin)) < 1e-3
    # and without the weight the pads hold to ψ = λ (φ = 2λ, Fig. 7)
    assert bool(wrench_equilibrium(tilted_pads(lam - 1e-6), mu, 0.0).holds)
    assert not bool(wrench_equilibrium(tilted_pads(lam + 1e-6), mu, 0.0).holds)


def test_two_point_contacts_cannot_resist_torque_about_their_line() -> None:
    frames = tilted_pads(0.0)
    off_axis = gravity_wrench(0.1, [0.0, 0.01, 0.0])  # COM beside the line: torque about it
    assert not bool(wrench_equilibrium(frames, 0.8, 0.0, off_axis, grip_force=5.0).holds)
    below = gravity_wrench(0.1, [0.0, 0.0, -0.01])  # COM below the line: none about it
    assert bool(wrench_equilibrium(frames, 0.8, 0.0, below, grip_force=5.0).holds)


# -- invariances ---------------------------------------------------------------------------------
@FAST
@given(
    seed=st.integers(0, 10_000),
    axis=st.tuples(*[st.floats(-1, 1)] * 3).filter(lambda v: np.linalg.norm(v) > 0.1),
    angle=st.floats(-math.pi, math.pi),
    shift=st.tuples(*[st.floats(-0.3, 0.3)] * 3),
    loaded=st.booleans(),
)
def test_two_fingers_are_invariant_under_rigid_motion_and_relabelling(seed, axis, angle, shift, loaded) -> None:  # noqa: ANN001
    rng = np.random.default_rng(seed)
    frames = ring_frames(rng, 2, tilt=0.5)
    w = gravity_wrench(0.1, rng.uniform(-0.003, 0.003, 3)) if loaded else None
    base = wrench_equilibrium(frames, 0.7, 0.002, w, grip_force=3.0)
    rot, t = rotation(axis, angle), np.asarray(shift)
    other = wrench_equilibrium(
        moved(frames, rot, t), 0.7, 0.002, None if w is None else moved_wrench(w, rot, t), grip_force=3.0
    )
    swapped = wrench_equilibrium(frames[::-1], 0.7, 0.002, w, grip_force=3.0)
    for res in (other, swapped):
        assert float(res.margin) == pytest.approx(float(base.margin), abs=1e-9)
        if abs(float(base.margin)) > 1e-9:
            assert bool(res.holds) == bool(base.holds)


@SLOW
@given(seed=st.integers(0, 10_000), angle=st.floats(-math.pi, math.pi), loaded=st.booleans())
def test_three_fingers_are_invariant_under_rigid_motion_and_relabelling(seed: int, angle: float, loaded: bool) -> None:
    rng = np.random.default_rng(seed)
    frames = ring_frames(rng, 3, tilt=0.5)
    w = gravity_wrench(0.1, [0.0, 0.0, 0.0]) if loaded else None
    base = wrench_equilibrium(frames, 0.6, 0.002, w, grip_force=3.0)
    rot, t = rotation([1.0, 2.0, 0.5], angle), np.array([0.1, -0.2, 0.05])
    other = wrench_equilibrium(
        moved(frames, rot, t), 0.6, 0.002, None if w is None else moved_wrench(w, rot, t), grip_force=3.0
    )
    perm = wrench_equilibrium([frames[2], frames[0], frames[1]], 0.6, 0.002, w, grip_force=3.0)
    for res in (other, perm):
        assert float(res.margin) == pytest.approx(float(base.margin), abs=2e-4)  # bisection tolerance
        if abs(float(base.margin)) > 2e-4:
            assert bool(res.holds) == bool(base.holds)
    np.testing.assert_allclose(perm.forces[[1, 2, 0]].sum(axis=0), base.forces.sum(axis=0), atol=1e-6)


@MIXED
@given(seed=st.integers(0, 10_000), mu=st.floats(0.2, 1.2), factor=st.floats(1.0, 3.0), n=st.sampled_from([2, 2, 3]))
def test_larger_friction_never_breaks_a_holding_grasp(seed: int, mu: float, factor: float, n: int) -> None:
    rng = np.random.default_rng(seed)
    frames = ring_frames(rng, n, tilt=0.6)
    w = gravity_wrench(0.1, [0.0, 0.0, 0.0])
    low = wrench_equilibrium(frames, mu, 0.002, w, grip_force=3.0, tolerance=1e-3)
    high = wrench_equilibrium(frames, mu * factor, 0.002, w, grip_force=3.0, tolerance=1e-3)
    if low.holds:
        assert high.holds


@MIXED
@given(seed=st.integers(0, 10_000), mass=st.floats(0.01, 0.5), factor=st.floats(1.0, 5.0), n=st.sampled_from([2, 2, 3]))
def test_a_heavier_object_never_holds_where_a_lighter_one_fails(seed: int, mass: float, factor: float, n: int) -> None:
    rng = np.random.default_rng(seed)
    frames = ring_frames(rng, n, tilt=0.6)
    com = rng.uniform(-0.002, 0.002, 3) if n > 2 else [0.0, 0.0, 0.0]
    light = wrench_equilibrium(frames, 0.7, 0.002, gravity_wrench(mass, com), grip_force=3.0, tolerance=1e-3)
    heavy = wrench_equilibrium(frames, 0.7, 0.002, gravity_wrench(mass * factor, com), grip_force=3.0, tolerance=1e-3)
    if heavy.holds:
        assert light.holds
    assert float(heavy.margin) <= float(light.margin) + 2e-3


# -- three and four fingers of real hands ---------------------------------------------------------
def test_a_generated_tripod_holds_where_no_pair_does() -> None:
    hand = load_hand(HandParameters(name="tri", n_fingers=3))
    grasp = ring_grasp(hand, Sphere(), height=0.10)
    c = resolve_contact("dragon-skin-30")  # λ ≈ 28.2° < 30°: every pair alone fails
    res = equilibrium(hand, grasp.q, c, wrench="gravity", obj=grasp.obj, grip_force=3.0)
    assert res.pairwise is not None and not res.pairwise.any_holds
    assert bool(res.holds)
    forces = res.wrench.forces
    np.testing.assert_allclose(forces.sum(axis=0), [0, 0, object_mass(grasp.obj) * STANDARD_GRAVITY], atol=1e-6)
    fr = contact_frames(hand, grasp.q, res.fingers)
    normal_forces = np.einsum("ic,ic->i", forces, np.stack([fr[f].normal for f in res.fingers]))
    assert np.all(normal_forces >= 0) and np.all(normal_forces <= 3.0 + 1e-6)


def test_spread_relaxation_bounds_the_corner_model() -> None:
    rng = np.random.default_rng(5)
    for _ in range(3):
        frames = ring_frames(rng, 3, tilt=0.6)
        corner = wrench_equilibrium(frames, 0.5, 0.004)
        spread = wrench_equilibrium(frames, 0.5, 0.004, relaxation="spread")
        assert float(spread.margin) >= float(corner.margin) - 2e-4
        assert spread.method == "spread" and np.all(spread.corners == -1)


# -- wrenches, masses and bad input ----------------------------------------------------------------
def test_gravity_wrench_and_masses() -> None:
    w = gravity_wrench(2.0, [0.1, 0.0, 0.0], direction=[0.0, 0.0, -3.0])
    np.testing.assert_allclose(w, [0, 0, -2 * STANDARD_GRAVITY, 0, 2 * STANDARD_GRAVITY * 0.1, 0])
    assert object_mass(Sphere()) == pytest.approx(DEFAULT_OBJECT_MASS)
    assert as_wrench(np.zeros(6)) is None  # no load: the scale-free squeeze
    assert float(margin_floor(0.5)) == pytest.approx(0.5 - math.pi / 2)


def test_bad_input_is_named() -> None:
    hand = load_hand()
    q = initial_grasp(hand, Sphere()).q
    frames = tilted_pads(0.1)
    with pytest.raises(InvalidInput, match=r"wrench: expected a \(6,\) force"):
        wrench_equilibrium(frames, 0.5, 0.001, np.zeros(5))
    with pytest.raises(InvalidInput, match=r"wrench: expected a \(6,\) force"):
        equilibrium(hand, q, "dragon-skin-30", wrench=[1.0, 2.0, 3.0])
    with pytest.raises(InvalidInput, match=r"wrench: expected None, 'gravity'"):
        equilibrium(hand, q, "dragon-skin-30", wrench="weight")
    for mass in (0.0, -1.0, math.nan):
        with pytest.raises(InvalidInput, match=r"mass: expected a finite value > 0"):
            equilibrium(hand, q, "dragon-skin-30", wrench="gravity", mass=mass)
    with pytest.raises(InvalidInput, match=r"expected two distinct fingers"):
        equilibrium(hand, q, "dragon-skin-30", fingers=("A", "A"), wrench="gravity")
    with pytest.raises(InvalidInput, match=r"at least two"):
        equilibrium(hand, q, "dragon-skin-30", fingers=("A",), wrench="gravity")
    with pytest.raises(InvalidInput, match=r"frames: expected at least two fingertips, got 1"):
        wrench_equilibrium(frames[:1], 0.5, 0.001)
    same = [frames[0], frames[0], frames[1]]
    with pytest.raises(InvalidInput, match=r"contacts 0 and 1: .*coincident contacts"):
        wrench_equilibrium(same, 0.5, 0.001)
    with pytest.raises(InvalidInput, match=r"coincident contacts"):
        wrench_equilibrium([frames[0], frames[0]], 0.5, 0.001, gravity_wrench(0.1, [0, 0, 0]))
    with pytest.raises(InvalidInput, match=r"grip force"):
        wrench_equilibrium(frames, 0.5, 0.001, gravity_wrench(0.1, [0, 0, 0]), grip_force=0.0)
    with pytest.raises(InvalidInput, match=r"relaxation: expected 'corners' or 'spread'"):
        wrench_equilibrium(frames, 0.5, 0.001, relaxation="hull")
    with pytest.raises(InvalidInput, match=r"gravity direction"):
        gravity_wrench(1.0, [0, 0, 0], direction=[0, 0, 0])
    # too heavy for the grip: the cones would have to open almost to half-spaces
    heavy = gravity_wrench(100.0, [0, 0, 0])
    res = wrench_equilibrium(frames, 0.5, 0.001, heavy, grip_force=0.1)
    assert not bool(res.holds) and float(margin_floor(res.friction_angle)) < float(res.margin) < -1.0
    np.testing.assert_allclose(res.forces.sum(axis=0), -heavy[:3], atol=1e-9)
    # a torque about the contacts' line: no pushing forces hold it, the margin is the floor
    off = wrench_equilibrium(frames, 0.5, 0.0, gravity_wrench(0.1, [0, 0.01, 0]), grip_force=5.0)
    assert float(off.margin) == float(margin_floor(off.friction_angle)) and np.all(off.forces == 0)


def test_masses_must_be_real_numbers_and_threads_agree() -> None:
    import threading

    for bad in (True, "1 kg", None):
        with pytest.raises(InvalidInput, match=r"mass: expected a finite value > 0"):
            gravity_wrench(bad, [0, 0, 0])
    frames = ring_frames(np.random.default_rng(3), 3, tilt=0.4)
    w = gravity_wrench(0.1, [0.0, 0.0, 0.0])
    want = float(wrench_equilibrium(frames, 0.6, 0.002, w, grip_force=3.0).margin)
    got: list[float] = []

    def work() -> None:
        got.append(float(wrench_equilibrium(frames, 0.6, 0.002, w, grip_force=3.0).margin))

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert got == [want] * 4  # the cached HiGHS problems are shared safely
