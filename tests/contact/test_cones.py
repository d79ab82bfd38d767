"""The array-level two-finger equilibrium test (graspopt.contact.cones), against independent paths."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspopt.contact.cones import (
    LINE_CORNERS,
    MIN_LINE_LENGTH,
    PairEquilibrium,
    friction_angle,
    pair_equilibrium,
    pairwise_equilibrium,
)
from graspopt.contact.frames import ContactFrame
from graspopt.errors import InvalidInput

from helpers import random_rotation

SETTINGS = settings(derandomize=True, max_examples=30, deadline=None)
OBJECT = 0.070  # [m] the paper's 70 mm sphere: distance between the two contacts


# -- helpers ---------------------------------------------------------------------------------
def unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def tangent_to(rng: np.random.Generator, n: np.ndarray) -> np.ndarray:
    return unit(np.cross(n, rng.normal(size=n.shape)))


def grasp_arrays(rng: np.random.Generator, n: int, tilt: float = 0.5):
    """Two fingertips about 70 mm apart along x, pads roughly facing each other.

    Returns (c_A, n_A, t1_A, c_B, n_B, t1_B), each (n, 3); normals tilted at random by about
    ``tilt`` rad, so that some grasps hold and some fail.
    """
    ca = np.array([-OBJECT / 2, 0, 0]) + rng.normal(scale=0.004, size=(n, 3))
    cb = np.array([OBJECT / 2, 0, 0]) + rng.normal(scale=0.004, size=(n, 3))
    na = unit(np.array([1.0, 0, 0]) + tilt * rng.normal(size=(n, 3)))
    nb = unit(np.array([-1.0, 0, 0]) + tilt * rng.normal(size=(n, 3)))
    return ca, na, tangent_to(rng, na), cb, nb, tangent_to(rng, nb)


def frames(arrays) -> tuple[ContactFrame, ContactFrame]:
    ca, na, ta, cb, nb, tb = arrays
    return ContactFrame(ca, na, ta), ContactFrame(cb, nb, tb)


def reference(arrays, mu: float, r: float):
    """Brute force, one grasp and one line at a time: corners, unit lines, arccos angles."""
    lam = math.atan(mu)
    out_margin, out_in_a, out_in_b = [], [], []
    for ca, na, ta, cb, nb, tb in zip(*arrays, strict=True):
        tas, tbs = np.cross(na, ta), np.cross(nb, tb)
        pa = [ca + s1 * r * ta + s2 * r * tas for s1 in (-1, 1) for s2 in (-1, 1)]
        pb = [cb + s1 * r * tb + s2 * r * tbs for s1 in (-1, 1) for s2 in (-1, 1)]
        margins, in_a, in_b = [], [], []
        for p in pa:
            for q in pb:
                u = (q - p) / np.linalg.norm(q - p)
                ang_a = math.acos(min(1.0, abs(float(u @ na))))
                ang_b = math.acos(min(1.0, abs(float(u @ nb))))
                margins.append(lam - max(ang_a, ang_b))
                in_a.append(ang_a <= lam)
                in_b.append(ang_b <= lam)
        out_margin.append(margins)
        out_in_a.append(in_a)
        out_in_b.append(in_b)
    return np.array(out_margin), np.array(out_in_a), np.array(out_in_b)


def antipodal(ca, na, cb, nb, mu: float):
    """The classic two-finger antipodal test: the line c_A -> c_B inside both friction cones.

    Written with the cross product (sin of the angle <= sin of the cone) on each side,
    a different path from the library's squared cosines; returns (holds, margin [rad]).
    """
    lam = math.atan(mu)
    u = unit(cb - ca)
    ang_a = np.arctan2(np.linalg.norm(np.cross(u, na), axis=-1), np.abs(np.sum(u * na, axis=-1)))
    ang_b = np.arctan2(np.linalg.norm(np.cross(u, nb), axis=-1), np.abs(np.sum(u * nb, axis=-1)))
    return (ang_a <= lam) & (ang_b <= lam), lam - np.maximum(ang_a, ang_b)


def fig7_frames(phi: np.ndarray, r_half_gap: float = OBJECT / 2):
    """Fig. 7 geometry: contacts 70 mm apart on x, distal links meeting at angle φ.

    Each distal link tilts by φ/2 towards the other finger, so each pad normal tilts by φ/2
    from the line between the contacts (model.md, "Figure 7").
    """
    phi = np.asarray(phi, dtype=float)
    s, c = np.sin(phi / 2), np.cos(phi / 2)
    z = np.zeros_like(phi)
    fa = ContactFrame(np.stack([-r_half_gap + z, z, z], -1), np.stack([c, z, -s], -1), np.stack([s, z, c], -1))
    fb = ContactFrame(np.stack([r_half_gap + z, z, z], -1), np.stack([-c, z, -s], -1), np.stack([-s, z, c], -1))
    return fa, fb


def assert_consistent(res: PairEquilibrium) -> None:
    """Invariants every result must satisfy, whatever the input."""
    assert np.isfinite(res.margin).all()
    np.testing.assert_array_equal(res.holding, res.in_cone_a & res.in_cone_b)
    np.testing.assert_array_equal(res.holds, res.holding.any(axis=-1))
    np.testing.assert_array_equal(res.holds, res.margin >= 0)
    np.testing.assert_array_equal(res.line_margin >= 0, res.holding)
    best = np.take_along_axis(res.line_margin, res.best_line[..., None], -1)[..., 0]
    np.testing.assert_allclose(best, res.margin, atol=1e-14)
    np.testing.assert_allclose(res.line_margin.max(axis=-1), res.margin, atol=1e-14)


# -- against independent implementations -----------------------------------------------------
@SETTINGS
@given(st.integers(0, 2**31 - 1), st.floats(0.1, 2.0), st.floats(0.0, 0.006))
def test_matches_brute_force_per_line(seed, mu, r):
    rng = np.random.default_rng(seed)
    arrays = grasp_arrays(rng, 20)
    res = pair_equilibrium(*frames(arrays), mu, r)
    ref_margin, ref_in_a, ref_in_b = reference(arrays, mu, r)
    np.testing.assert_allclose(res.line_margin, ref_margin, atol=1e-7)  # acos near 0: ~1e-8
    np.testing.assert_allclose(res.margin, ref_margin.max(axis=1), atol=1e-7)
    clear = np.abs(ref_margin) > 1e-6  # away from a cone edge the decisions must agree
    lam = math.atan(mu)
    ang_a = lam - res.angle_a
    np.testing.assert_array_equal(res.in_cone_a[np.abs(ang_a) > 1e-6], ref_in_a[np.abs(ang_a) > 1e-6])
    ang_b = lam - res.angle_b
    np.testing.assert_array_equal(res.in_cone_b[np.abs(ang_b) > 1e-6], ref_in_b[np.abs(ang_b) > 1e-6])
    np.testing.assert_array_equal(res.holding[clear], (ref_margin >= 0)[clear])
    assert_consistent(res)


@SETTINGS
@given(st.integers(0, 2**31 - 1), st.floats(0.05, 3.0))
def test_zero_radius_is_the_classic_antipodal_test(seed, mu):
    rng = np.random.default_rng(seed)
    ca, na, ta, cb, nb, tb = grasp_arrays(rng, 200, tilt=0.6 * math.atan(mu))
    res = pair_equilibrium(ContactFrame(ca, na, ta), ContactFrame(cb, nb, tb), mu, 0.0)
    holds, margin = antipodal(ca, na, cb, nb, mu)
    assert holds.any() and (~holds).any()
    np.testing.assert_allclose(res.margin, margin, atol=1e-13)
    clear = np.abs(margin) > 1e-12
    np.testing.assert_array_equal(res.holds[clear], holds[clear])
    # all 16 lines are the line c_A -> c_B
    np.testing.assert_allclose(res.directions, np.broadcast_to(unit(cb - ca)[:, None], (200, 16, 3)), atol=1e-15)
    np.testing.assert_array_equal(res.holding, np.broadcast_to(res.holds[:, None], (200, 16)))
    assert_consistent(res)


def test_lines_and_directions_follow_the_documented_indexing():
    rng = np.random.default_rng(5)
    arrays = grasp_arrays(rng, 4)
    fa, fb = frames(arrays)
    res = pair_equilibrium(fa, fb, 0.8, 0.003)
    pa, pb = fa.interval_points(0.003), fb.interval_points(0.003)
    np.testing.assert_allclose(res.points_a, pa, atol=1e-16)
    np.testing.assert_allclose(res.points_b, pb, atol=1e-16)
    for k, (i, j) in enumerate(LINE_CORNERS):
        assert k == 4 * i + j
        np.testing.assert_array_equal(res.lines[:, k, 0], res.points_a[:, i])
        np.testing.assert_array_equal(res.lines[:, k, 1], res.points_b[:, j])
        np.testing.assert_allclose(res.directions[:, k], unit(pb[:, j] - pa[:, i]), atol=1e-15)
    assert res.lines.shape == (4, 16, 2, 3)


def test_swapping_the_fingers_transposes_the_lines():
    rng = np.random.default_rng(8)
    fa, fb = frames(grasp_arrays(rng, 300))
    ab = pair_equilibrium(fa, fb, 0.6, 0.004)
    ba = pair_equilibrium(fb, fa, 0.6, 0.004)
    transpose = 4 * LINE_CORNERS[:, 1] + LINE_CORNERS[:, 0]
    np.testing.assert_array_equal(ba.holds, ab.holds)
    np.testing.assert_allclose(ba.margin, ab.margin, atol=1e-15)
    np.testing.assert_array_equal(ba.holding[:, transpose], ab.holding)
    np.testing.assert_array_equal(ba.in_cone_a[:, transpose], ab.in_cone_b)


# -- invariances -----------------------------------------------------------------------------
@SETTINGS
@given(st.integers(0, 2**31 - 1), st.floats(0.2, 1.5), st.floats(0.0, 0.006))
def test_rigid_motion_changes_nothing(seed, mu, r):
    rng = np.random.default_rng(seed)
    arrays = grasp_arrays(rng, 100)
    R = random_rotation(rng)
    t = rng.uniform(-1.0, 1.0, size=3)  # [m]
    ca, na, ta, cb, nb, tb = arrays
    moved = (ca @ R.T + t, na @ R.T, ta @ R.T, cb @ R.T + t, nb @ R.T, tb @ R.T)
    res = pair_equilibrium(*frames(arrays), mu, r)
    mov = pair_equilibrium(*frames(moved), mu, r)
    np.testing.assert_allclose(mov.margin, res.margin, atol=1e-12)
    np.testing.assert_allclose(mov.line_margin, res.line_margin, atol=1e-12)
    clear = np.abs(res.line_margin) > 1e-10
    np.testing.assert_array_equal(mov.holding[clear], res.holding[clear])
    np.testing.assert_array_equal(mov.holds[np.abs(res.margin) > 1e-10], res.holds[np.abs(res.margin) > 1e-10])
    np.testing.assert_allclose(mov.lines, res.lines @ R.T + t, atol=1e-13)
    assert_consistent(mov)


@SETTINGS
@given(st.integers(0, 2**31 - 1), st.floats(0.2, 1.5), st.floats(0.0, 0.006))
def test_mirroring_mirrors_the_result(seed, mu, r):
    """Reflect everything through a plane: same verdict and margin, mirrored lines.

    A reflection M reverses cross products, so the mirrored frame's t2 = n' × t1' is −M t2:
    corner (s1, s2) maps to corner (s1, −s2), index j -> j ^ 1, and line k -> k ^ 5.
    """
    rng = np.random.default_rng(seed)
    arrays = grasp_arrays(rng, 100)
    m = unit(rng.normal(size=3))
    M = np.eye(3) - 2.0 * np.outer(m, m)
    offset = rng.uniform(-0.2, 0.2) * m  # [m] plane not through the origin
    ca, na, ta, cb, nb, tb = arrays
    mirrored = (ca @ M + offset, na @ M, ta @ M, cb @ M + offset, nb @ M, tb @ M)
    res = pair_equilibrium(*frames(arrays), mu, r)
    mir = pair_equilibrium(*frames(mirrored), mu, r)
    perm = np.arange(16) ^ 5
    np.testing.assert_allclose(mir.margin, res.margin, atol=1e-12)
    np.testing.assert_allclose(mir.line_margin[:, perm], res.line_margin, atol=1e-12)
    clear = np.abs(res.line_margin) > 1e-10
    np.testing.assert_array_equal(mir.holding[:, perm][clear], res.holding[clear])
    np.testing.assert_array_equal(mir.holds[np.abs(res.margin) > 1e-10], res.holds[np.abs(res.margin) > 1e-10])
    np.testing.assert_allclose(mir.lines[:, perm], res.lines @ M + offset, atol=1e-13)
    assert_consistent(mir)


# -- monotonicity ----------------------------------------------------------------------------
@SETTINGS
@given(st.integers(0, 2**31 - 1), st.floats(0.05, 2.0), st.floats(0.0, 2.0), st.floats(0.0, 0.006))
def test_larger_friction_never_breaks_a_grasp(seed, mu, extra, r):
    rng = np.random.default_rng(seed)
    fa, fb = frames(grasp_arrays(rng, 300, tilt=0.7))
    low = pair_equilibrium(fa, fb, mu, r)
    high = pair_equilibrium(fa, fb, mu + extra, r)
    assert not (low.holds & ~high.holds).any()
    assert not (low.holding & ~high.holding).any()
    # the lines do not depend on μ: the margin grows by exactly Δλ
    np.testing.assert_allclose(high.margin - low.margin, math.atan(mu + extra) - math.atan(mu), atol=1e-14)


def symmetric_arrays(rng: np.random.Generator, n: int):
    """Grasps in which B is A's mirror image through the bisector plane of the contacts."""
    ca, na, ta, cb, _, _ = grasp_arrays(rng, n, tilt=0.7)
    m = unit(cb - ca)
    mid = 0.5 * (ca + cb)

    def reflect(v: np.ndarray) -> np.ndarray:
        return v - 2.0 * np.sum(v * m, axis=-1, keepdims=True) * m

    return ca, na, ta, mid + reflect(ca - mid), reflect(na), reflect(ta)


@SETTINGS
@given(st.integers(0, 2**31 - 1), st.floats(0.1, 1.5), st.floats(1e-4, 0.008))
def test_larger_radius_never_breaks_a_mirror_symmetric_grasp(seed, mu, r):
    """In a mirror-symmetric grasp the lines k with j = i ^ 1 are parallel to c_A -> c_B
    for every r, so what holds at r = 0 holds at any r, and the margin never drops."""
    rng = np.random.default_rng(seed)
    arrays = symmetric_arrays(rng, 300)
    fa, fb = frames(arrays)
    rigid = pair_equilibrium(fa, fb, mu, 0.0)
    soft = pair_equilibrium(fa, fb, mu, r)
    assert rigid.holds.any()
    assert not (rigid.holds & ~soft.holds).any()
    assert (soft.margin >= rigid.margin - 1e-12).all()
    parallel = 4 * np.arange(4) + (np.arange(4) ^ 1)
    ca, _, _, cb, _, _ = arrays
    np.testing.assert_allclose(
        np.abs(np.sum(soft.directions[:, parallel] * unit(cb - ca)[:, None], axis=-1)), 1.0, atol=1e-12
    )


def test_larger_radius_can_break_a_grasp_in_general():
    """Pinned counterexample to monotonicity in r (documented in graspopt.contact.cones).

    Antipodal pads (n_A = +x, n_B = −x, 70 mm apart) whose tangent squares are turned by 45°
    about x against each other: no corner of B faces a corner of A, the closest pair is
    2√2 sin(π/8) r apart sideways, so every line tilts by at least atan(1.0824 r / d), and the
    grasp fails once that exceeds λ, although it holds at r = 0 with margin λ.
    """
    d, mu = OBJECT, 0.05
    lam = math.atan(mu)
    fa = ContactFrame([-d / 2, 0, 0], [1.0, 0, 0], [0, 0, 1.0])
    s = math.sqrt(0.5)
    fb = ContactFrame([d / 2, 0, 0], [-1.0, 0, 0], [0, s, s])
    radii = np.array([0.0, 0.001, 0.002, 0.003, 0.004, 0.005])
    res = pair_equilibrium(fa, fb, mu, radii)
    offset = 2 * math.sqrt(2) * math.sin(math.pi / 8)
    np.testing.assert_allclose(res.margin, lam - np.arctan(offset * radii / d), atol=1e-14)
    r_loss = d * math.tan(lam) / offset  # 3.23 mm
    np.testing.assert_array_equal(res.holds, radii <= r_loss)
    assert res.holds[0] and not res.holds[-1]


# -- Figure 7: the loss angle is 2λ whatever r -----------------------------------------------
def loss_angle(mu: float, r: float) -> float:
    """The intersection angle φ [rad] where the Fig. 7 grasp fails: sweep, then bisection."""
    phis = np.radians(np.arange(0.0, 140.5, 1.0))
    holds = pair_equilibrium(*fig7_frames(phis), mu, r).holds
    assert holds[0], "the parallel start must hold"
    first_fail = int(np.argmin(holds))
    assert not holds[first_fail] and holds[:first_fail].all() and not holds[first_fail:].any()
    lo, hi = phis[first_fail - 1], phis[first_fail]
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if pair_equilibrium(*fig7_frames(mid), mu, r).holds:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@pytest.mark.parametrize("mu", [0.3, 0.6, 1.0, 1.6])
@pytest.mark.parametrize("r", [0.0, 0.001, 0.003, 0.006])
def test_fig7_loss_angle_is_twice_the_friction_angle_for_any_radius(mu, r):
    assert loss_angle(mu, r) == pytest.approx(2 * math.atan(mu), abs=1e-9)
    phis = np.radians(np.linspace(0.0, 140.0, 281))
    res = pair_equilibrium(*fig7_frames(phis), mu, r)
    np.testing.assert_allclose(res.margin, math.atan(mu) - phis / 2, atol=1e-12)
    assert_consistent(res)


def test_fig7_best_line_is_parallel_to_the_contacts():
    res = pair_equilibrium(*fig7_frames(np.radians([10.0, 40.0, 80.0])), 0.7, 0.004)
    np.testing.assert_allclose(np.abs(res.directions[np.arange(3), res.best_line, 0]), 1.0, atol=1e-12)


# -- edges and consistency -------------------------------------------------------------------
def test_edge_cases_are_sign_consistent():
    """Friction coefficients bisected onto each grasp's edge: holds == (margin >= 0) always."""
    rng = np.random.default_rng(21)
    fa, fb = frames(grasp_arrays(rng, 200))
    lo, hi = np.full(200, 1e-3), np.full(200, 50.0)
    assert pair_equilibrium(fa, fb, hi, 0.002).holds.all()
    for _ in range(70):
        mid = 0.5 * (lo + hi)
        h = pair_equilibrium(fa, fb, mid, 0.002).holds
        hi = np.where(h, mid, hi)
        lo = np.where(h, lo, mid)
    for mu in (lo, hi):
        res = pair_equilibrium(fa, fb, mu, 0.002)
        assert_consistent(res)
        assert np.abs(res.margin).max() < 1e-12
    assert pair_equilibrium(fa, fb, hi, 0.002).holds.all()
    assert not pair_equilibrium(fa, fb, lo, 0.002).holds.any()


def test_batch_shapes_broadcast_and_match_one_by_one():
    rng = np.random.default_rng(13)
    ca, na, ta, cb, nb, tb = grasp_arrays(rng, 12)
    fa = ContactFrame(ca.reshape(3, 4, 3), na.reshape(3, 4, 3), ta.reshape(3, 4, 3))
    fb = ContactFrame(cb.reshape(3, 4, 3), nb.reshape(3, 4, 3), tb.reshape(3, 4, 3))
    mu = np.array([0.4, 0.8, 1.2, 1.6])
    res = pair_equilibrium(fa, fb, mu, 0.002)
    assert res.batch_shape == (3, 4) and res.holding.shape == (3, 4, 16)
    for k in range(12):
        i, j = divmod(k, 4)
        one = pair_equilibrium(ContactFrame(ca[k], na[k], ta[k]), ContactFrame(cb[k], nb[k], tb[k]), mu[j], 0.002)
        assert one.batch_shape == ()
        np.testing.assert_array_equal(one.holding, res.holding[i, j])
        assert float(one.margin) == pytest.approx(float(res.margin[i, j]), abs=1e-15)
    # one fixed frame A against a batch of B
    fixed = pair_equilibrium(ContactFrame(ca[0], na[0], ta[0]), fb, 0.8, 0.002)
    assert fixed.batch_shape == (3, 4)
    sel = res.select((slice(None), 1))
    assert sel.batch_shape == (3,)
    np.testing.assert_array_equal(sel.margin, res.margin[:, 1])


def test_result_is_frozen():
    rng = np.random.default_rng(0)
    res = pair_equilibrium(*frames(grasp_arrays(rng, 3)), 0.5, 0.001)
    with pytest.raises(ValueError):
        res.holds[0] = True
    with pytest.raises(AttributeError):
        res.margin = np.zeros(3)  # type: ignore[misc]


# -- more than two fingers -------------------------------------------------------------------
def test_pairwise_equals_each_pair_alone():
    rng = np.random.default_rng(17)
    ca, na, ta, cb, nb, tb = grasp_arrays(rng, 50)
    cc = np.array([0.0, OBJECT / 2, 0.0]) + rng.normal(scale=0.004, size=(50, 3))
    nc = unit(np.array([0.0, -1.0, 0.0]) + 0.5 * rng.normal(size=(50, 3)))
    tips = {
        "index": ContactFrame(ca, na, ta),
        "thumb": ContactFrame(cb, nb, tb),
        "middle": ContactFrame(cc, nc, tangent_to(rng, nc)),
    }
    res = pairwise_equilibrium(tips, 0.7, 0.003)
    assert res.names == ("index", "thumb", "middle")
    assert res.pairs == (("index", "thumb"), ("index", "middle"), ("thumb", "middle"))
    assert res.holds.shape == (50, 3) and res.any_holds.shape == (50,)
    for p, (a, b) in enumerate(res.pairs):
        alone = pair_equilibrium(tips[a], tips[b], 0.7, 0.003)
        np.testing.assert_array_equal(res.holds[:, p], alone.holds)
        np.testing.assert_allclose(res.margin[:, p], alone.margin, atol=1e-15)
        np.testing.assert_array_equal(res.pair(a, b).holding, alone.holding)
    np.testing.assert_array_equal(res.any_holds, res.holds.any(axis=1))
    np.testing.assert_array_equal(res.best_pair, np.argmax(res.margin, axis=1))
    with pytest.raises(
        InvalidInput,
        match=r"expected one of the tested pairs .* got \('thumb', 'index'\) \(tested as \('index', 'thumb'\)\)",
    ):
        res.pair("thumb", "index")
    seq = pairwise_equilibrium([tips["index"], tips["thumb"]], 0.7, 0.003)
    assert seq.pairs == (("0", "1"),)
    np.testing.assert_array_equal(seq.holds[:, 0], res.holds[:, 0])


# -- bad input -------------------------------------------------------------------------------
def test_bad_input_is_rejected():
    rng = np.random.default_rng(1)
    fa, fb = frames(grasp_arrays(rng, 3))
    with pytest.raises(InvalidInput, match=r"expected a finite friction coefficient > 0 \[-\], got 0.0"):
        pair_equilibrium(fa, fb, 0.0, 0.001)
    with pytest.raises(InvalidInput, match=r"expected a finite friction coefficient > 0 \[-\], got -0.5"):
        pair_equilibrium(fa, fb, -0.5, 0.001)
    with pytest.raises(
        InvalidInput, match=r"expected a finite friction coefficient > 0 \[-\], got nan at index \(1,\)"
    ):
        pair_equilibrium(fa, fb, [0.5, np.nan, 0.5], 0.001)
    with pytest.raises(InvalidInput, match=r"expected a finite friction coefficient > 0 \[-\], got inf"):
        friction_angle(np.inf)
    with pytest.raises(InvalidInput, match=r"expected a finite clearance radius >= 0 \[m\], got -0.001"):
        pair_equilibrium(fa, fb, 0.5, -0.001)
    with pytest.raises(InvalidInput, match=r"expected a finite clearance radius >= 0 \[m\], got nan"):
        pair_equilibrium(fa, fb, 0.5, np.nan)
    with pytest.raises(InvalidInput, match=r"expected frame_b as a graspopt.contact.frames.ContactFrame, got ndarray"):
        pair_equilibrium(fa, np.zeros((3, 3)), 0.5, 0.001)
    with pytest.raises(
        InvalidInput,
        match=r"broadcastable batch shapes, got frame_a \(3,\), frame_b \(3,\), friction coefficient \(2,\)",
    ):
        pair_equilibrium(fa, fb, [0.5, 0.6], 0.001)
    other = ContactFrame(np.zeros((4, 3)), [1.0, 0, 0], [0, 0, 1.0])
    with pytest.raises(InvalidInput, match=r"got frame_a \(3,\), frame_b \(4,\)"):
        pair_equilibrium(fa, other, 0.5, 0.001)
    with pytest.raises(InvalidInput, match=r"expected a unit pad normal .* got \|v\| = 1.1"):
        ContactFrame([0.0, 0, 0], [1.1, 0, 0], [0, 0, 1.0])
    with pytest.raises(InvalidInput, match=r"expected finite values in contact point"):
        ContactFrame([np.nan, 0, 0], [1.0, 0, 0], [0, 0, 1.0])
    # coincident interval points: no direction, no NaN out
    same = ContactFrame([0.0, 0, 0], [1.0, 0, 0], [0, 0, 1.0])
    with pytest.raises(
        InvalidInput,
        match=rf"at least {MIN_LINE_LENGTH:g} m apart .* got a line of length 0.0 m at batch index \(\), line 0",
    ):
        pair_equilibrium(same, same, 0.5, 0.0)
    with pytest.raises(InvalidInput, match=r"expected at least two fingertip frames, got 1"):
        pairwise_equilibrium({"a": fa}, 0.5, 0.001)
    with pytest.raises(
        InvalidInput, match=r"expected frames\['b'\] as a graspopt.contact.frames.ContactFrame, got str"
    ):
        pairwise_equilibrium({"a": fa, "b": "tip"}, 0.5, 0.001)
    with pytest.raises(InvalidInput, match=r"expected a mapping or sequence of ContactFrames, got str"):
        pairwise_equilibrium("ab", 0.5, 0.001)
