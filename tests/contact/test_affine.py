"""Interval and affine arithmetic (graspopt.contact.affine), checked against sampling and closed forms."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspopt.contact.affine import AffineForm, Interval, sign_patterns
from graspopt.errors import InvalidInput

from helpers import random_rotation

SETTINGS = settings(derandomize=True, max_examples=60, deadline=None)


def random_form(rng: np.random.Generator, batch: tuple[int, ...], d: int, k: int) -> AffineForm:
    return AffineForm(rng.normal(size=batch + (d,)), rng.normal(size=batch + (d, k)))


# -- sign patterns ---------------------------------------------------------------------------
@pytest.mark.parametrize("k", [0, 1, 2, 3, 5])
def test_sign_patterns_follow_itertools_product_order(k):
    expected = np.array(list(itertools.product((-1.0, 1.0), repeat=k))).reshape(2**k, k)
    np.testing.assert_array_equal(sign_patterns(k), expected)


def test_sign_patterns_rejects_too_many_symbols():
    with pytest.raises(InvalidInput, match=r"expected a number of noise symbols in \[0, 16\], got 17"):
        sign_patterns(17)


# -- Interval --------------------------------------------------------------------------------
def test_interval_arithmetic_by_hand():
    a = Interval([1.0, -2.0], [2.0, 3.0])
    b = Interval([0.5, 0.0], [1.0, 1.0])
    s = a + b
    np.testing.assert_array_equal(s.lo, [1.5, -2.0])
    np.testing.assert_array_equal(s.hi, [3.0, 4.0])
    d = a - b
    np.testing.assert_array_equal(d.lo, [0.0, -3.0])
    np.testing.assert_array_equal(d.hi, [1.5, 3.0])
    n = a.scale(-2.0)
    np.testing.assert_array_equal(n.lo, [-4.0, -6.0])
    np.testing.assert_array_equal(n.hi, [-2.0, 4.0])
    h = a.hull(Interval([3.0, -1.0], [4.0, 0.0]))
    np.testing.assert_array_equal(h.lo, [1.0, -2.0])
    np.testing.assert_array_equal(h.hi, [4.0, 3.0])
    np.testing.assert_array_equal(a.contains([2.0, 3.5]), [True, False])
    np.testing.assert_array_equal(a.contains([2.0, 3.5], atol=0.5), [True, True])
    np.testing.assert_array_equal(a.mid, [1.5, 0.5])
    np.testing.assert_array_equal(a.radius, [0.5, 2.5])
    t = a + np.array([1.0, 1.0])
    np.testing.assert_array_equal(t.lo, [2.0, -1.0])


@SETTINGS
@given(st.integers(0, 2**31 - 1), st.floats(-3.0, 3.0))
def test_interval_operations_contain_all_sampled_results(seed, factor):
    rng = np.random.default_rng(seed)
    lo = rng.normal(size=(5, 3))
    a = Interval(lo, lo + rng.random((5, 3)))
    lo = rng.normal(size=(5, 3))
    b = Interval(lo, lo + rng.random((5, 3)))
    x = a.lo + rng.random((200, 5, 3)) * a.width
    y = b.lo + rng.random((200, 5, 3)) * b.width
    assert (a + b).contains(x + y).all()
    assert (a - b).contains(x - y).all()
    assert a.scale(factor).contains(factor * x).all()
    assert a.hull(b).contains(x).all() and a.hull(b).contains(y).all()


def test_interval_hull_of_points_is_tight():
    rng = np.random.default_rng(1)
    p = rng.normal(size=(50, 3))
    box = Interval.hull_of(p)
    np.testing.assert_array_equal(box.lo, p.min(axis=0))
    np.testing.assert_array_equal(box.hi, p.max(axis=0))


def test_interval_rejects_bad_bounds():
    with pytest.raises(InvalidInput, match=r"expected lo <= hi, got lo = .*2\.0.* > hi = .*1\.0.* at index \(1,\)"):
        Interval([0.0, 2.0], [1.0, 1.0])
    with pytest.raises(InvalidInput, match=r"expected finite values in Interval.lo, got nan"):
        Interval([np.nan], [1.0])
    with pytest.raises(InvalidInput, match=r"broadcastable shapes, got \(2,\) and \(3,\)"):
        Interval([0.0, 0.0], [1.0, 1.0, 1.0])
    with pytest.raises(InvalidInput, match=r"expected an Interval to take the hull with, got list"):
        Interval([0.0], [1.0]).hull([0.0, 1.0])
    with pytest.raises(InvalidInput, match=r"expected atol >= 0, got -1"):
        Interval([0.0], [1.0]).contains([0.5], atol=-1)


def test_interval_is_frozen():
    a = Interval([0.0], [1.0])
    with pytest.raises(ValueError):
        a.lo[0] = 5.0
    with pytest.raises(AttributeError):
        a.lo = np.array([3.0])  # type: ignore[misc]


# -- AffineForm: guaranteed and exact bounds -------------------------------------------------
@SETTINGS
@given(st.integers(0, 2**31 - 1), st.integers(1, 6), st.integers(1, 4))
def test_bounds_contain_every_sampled_point_and_are_attained(seed, k, d):
    rng = np.random.default_rng(seed)
    f = random_form(rng, (4,), d, k)
    box = f.bounds()
    eps = rng.uniform(-1.0, 1.0, size=(300, 1, k))
    x = f.evaluate(eps)  # (300, 4, d)
    assert box.contains(x, atol=1e-12).all()
    corners = f.corners()  # (4, 2**k, d)
    np.testing.assert_allclose(corners.min(axis=-2), box.lo, atol=1e-12)
    np.testing.assert_allclose(corners.max(axis=-2), box.hi, atol=1e-12)


@SETTINGS
@given(st.integers(0, 2**31 - 1), st.integers(1, 5))
def test_corners_equal_evaluate_at_sign_patterns(seed, k):
    rng = np.random.default_rng(seed)
    f = random_form(rng, (3,), 3, k)
    S = sign_patterns(k)
    expected = np.stack([f.evaluate(np.broadcast_to(s, (3, k))) for s in S], axis=1)
    np.testing.assert_allclose(f.corners(), expected, atol=1e-14)


@SETTINGS
@given(st.integers(0, 2**31 - 1), st.integers(1, 4))
def test_linear_map_bounds_are_exact(seed, m):
    """For a box x ∈ [mid ± rad], M x ranges exactly over M mid ± |M| rad (interval formula)."""
    rng = np.random.default_rng(seed)
    mid = rng.normal(size=(6, 3))
    rad = rng.random((6, 3))
    M = rng.normal(size=(6, m, 3))
    f = AffineForm.from_interval(Interval(mid - rad, mid + rad)).linear_map(M)
    box = f.bounds()
    centre = np.einsum("nij,nj->ni", M, mid)
    half = np.einsum("nij,nj->ni", np.abs(M), rad)
    np.testing.assert_allclose(box.lo, centre - half, atol=1e-12)
    np.testing.assert_allclose(box.hi, centre + half, atol=1e-12)
    # and the form is M applied to every sampled point
    eps = rng.uniform(-1, 1, size=(6, 3))
    x = mid + rad * eps
    np.testing.assert_allclose(f.evaluate(eps), np.einsum("nij,nj->ni", M, x), atol=1e-12)


def test_rotation_keeps_noise_symbol_structure_and_undoes_exactly():
    rng = np.random.default_rng(7)
    R = random_rotation(rng)
    box = AffineForm.from_interval(Interval(-np.ones(3), np.ones(3)))
    rotated = box.rotate(R)
    assert rotated.n_symbols == 3
    # each deviation vector is rotated, its length kept
    np.testing.assert_allclose(rotated.deviations, R @ box.deviations, atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(rotated.deviations, axis=0), 1.0, atol=1e-15)
    np.testing.assert_allclose(rotated.corners(), box.corners() @ R.T, atol=1e-15)
    back = rotated.rotate(R.T)
    np.testing.assert_allclose(back.deviations, box.deviations, atol=1e-14)
    np.testing.assert_allclose(back.bounds().lo, -1.0, atol=1e-14)
    # plain interval arithmetic wraps: rotating the bounds box and back grows it
    iv = Interval(-np.ones(3), np.ones(3))
    once = Interval(-np.abs(R) @ iv.radius, np.abs(R) @ iv.radius)
    twice = np.abs(R.T) @ once.radius
    assert (twice > 1.0 + 1e-3).any()


def test_shared_symbols_cancel_and_different_counts_pad():
    rng = np.random.default_rng(3)
    x = random_form(rng, (), 3, 2)
    z = x - x
    np.testing.assert_array_equal(z.deviations, 0.0)
    np.testing.assert_array_equal(z.bounds().width, 0.0)
    y = random_form(rng, (), 3, 4)
    s = x + y
    assert s.n_symbols == 4
    eps = rng.uniform(-1, 1, 4)
    np.testing.assert_allclose(s.evaluate(eps), x.evaluate(eps[:2]) + y.evaluate(eps), atol=1e-14)
    np.testing.assert_allclose((y - x).evaluate(eps), y.evaluate(eps) - x.evaluate(eps[:2]), atol=1e-14)
    # interval arithmetic cannot see the dependency: [x] - [x] is twice as wide as [x]
    ib = x.bounds()
    np.testing.assert_allclose((ib - ib).width, 2 * ib.width)


def test_scale_translate_transform_and_dot():
    rng = np.random.default_rng(4)
    f = random_form(rng, (5,), 3, 3)
    eps = rng.uniform(-1, 1, size=(5, 3))
    x = f.evaluate(eps)
    s = rng.normal(size=5)
    np.testing.assert_allclose(f.scale(s).evaluate(eps), s[:, None] * x, atol=1e-14)
    np.testing.assert_allclose((-2.0 * f).evaluate(eps), -2.0 * x, atol=1e-14)
    t = rng.normal(size=3)
    np.testing.assert_allclose((f + t).evaluate(eps), x + t, atol=1e-14)
    np.testing.assert_allclose((t - f).evaluate(eps), t - x, atol=1e-14)
    np.testing.assert_array_equal(f.translate(t).deviations, f.deviations)
    R = random_rotation(rng)
    np.testing.assert_allclose(f.transform(R, t).evaluate(eps), x @ R.T + t, atol=1e-14)
    w = rng.normal(size=3)
    g = f.dot(w)
    assert g.value_ndim == 0 and g.batch_shape == (5,)
    np.testing.assert_allclose(g.evaluate(eps), x @ w, atol=1e-14)
    assert g.corners().shape == (5, 8)
    assert g.bounds().contains(x @ w, atol=1e-14).all()


def test_scalar_valued_form_from_interval():
    f = AffineForm.from_interval(Interval([0.0, 1.0], [2.0, 5.0]), value_ndim=0)
    assert f.batch_shape == (2,) and f.value_shape == () and f.n_symbols == 1
    np.testing.assert_array_equal(f.corners(), [[0.0, 2.0], [1.0, 5.0]])


def test_affine_form_is_frozen():
    f = AffineForm(np.zeros(3), np.eye(3))
    with pytest.raises(ValueError):
        f.center[0] = 1.0
    with pytest.raises(AttributeError):
        f.center = np.ones(3)  # type: ignore[misc]


def test_affine_form_rejects_bad_input():
    with pytest.raises(
        InvalidInput, match=r"expected deviations of shape center.shape \+ \(k,\) = \(3,\) \+ \(k,\), got \(2, 2\)"
    ):
        AffineForm(np.zeros(3), np.zeros((2, 2)))
    with pytest.raises(InvalidInput, match=r"expected finite values in AffineForm.center, got nan"):
        AffineForm([np.nan, 0.0, 0.0], np.eye(3))
    with pytest.raises(InvalidInput, match=r"expected value_ndim 0 or 1, got 2"):
        AffineForm(np.zeros(3), np.eye(3), value_ndim=2)
    f = AffineForm(np.zeros(3), np.eye(3))
    with pytest.raises(InvalidInput, match=r"expected a rotation matrix .* got \|R\^T R - I\| = 3"):
        f.rotate(2.0 * np.eye(3))
    with pytest.raises(InvalidInput, match=r"det R = -1"):
        f.rotate(np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(InvalidInput, match=r"expected a matrix of shape \(\.\.\., m, 3\), got \(3, 2\)"):
        f.linear_map(np.zeros((3, 2)))
    with pytest.raises(InvalidInput, match=r"expected noise symbols in \[-1, 1\], got max \|eps\| = 2"):
        f.evaluate([2.0, 0.0, 0.0])
    with pytest.raises(InvalidInput, match=r"expected eps of shape \(\.\.\., 3\), got \(2,\)"):
        f.evaluate([0.0, 0.0])
    with pytest.raises(InvalidInput, match=r"expected forms of the same value_ndim, got 1 and 0"):
        f + f.dot([1.0, 0.0, 0.0])
    with pytest.raises(InvalidInput, match=r"expected a number of noise symbols in \[0, 16\], got 17"):
        AffineForm(np.zeros(3), np.zeros((3, 17))).corners()
