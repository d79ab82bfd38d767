"""The soft contact's clearance box and interval points (graspopt.contact.frames)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspopt.contact.affine import AffineForm
from graspopt.contact.frames import CORNER_SIGNS, ContactFrame, clearance_box, interval_points
from graspopt.errors import InvalidInput

SETTINGS = settings(derandomize=True, max_examples=40, deadline=None)


def random_frames(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Random points [m], unit normals and unit tangents ⟂ the normals, shape (n, 3)."""
    c = rng.normal(scale=0.05, size=(n, 3))
    nrm = rng.normal(size=(n, 3))
    nrm /= np.linalg.norm(nrm, axis=-1, keepdims=True)
    t = rng.normal(size=(n, 3))
    t -= np.sum(t * nrm, axis=-1, keepdims=True) * nrm
    t /= np.linalg.norm(t, axis=-1, keepdims=True)
    return c, nrm, t


def test_prototype_finger_a_frame_orientation():
    """Finger A at θ = 0: pad faces +x, distal link along +z, so t2 = n × t1 = −y."""
    f = ContactFrame([-0.03, 0.0, 0.2], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    np.testing.assert_array_equal(f.tangent2, [0.0, -1.0, 0.0])
    np.testing.assert_array_equal(f.basis, [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
    p = f.interval_points(0.002)
    expected = [
        [-0.03, 0.002, 0.198],  # − t1 − t2
        [-0.03, -0.002, 0.198],  # − t1 + t2
        [-0.03, 0.002, 0.202],  # + t1 − t2
        [-0.03, -0.002, 0.202],  # + t1 + t2
    ]
    np.testing.assert_allclose(p, expected, atol=1e-15)


@SETTINGS
@given(st.integers(0, 2**31 - 1), st.floats(0.0, 0.01))
def test_interval_points_match_the_written_formula_and_the_face_form(seed, r):
    rng = np.random.default_rng(seed)
    c, n, t1 = random_frames(rng, 7)
    t2 = np.cross(n, t1)
    p = interval_points(c, n, t1, r)
    assert p.shape == (7, 4, 3)
    for j, (s1, s2) in enumerate(CORNER_SIGNS):
        np.testing.assert_allclose(p[:, j], c + s1 * r * t1 + s2 * r * t2, atol=1e-15)
    # the corners of the face's affine form c + r (ε2 t1 + ε3 t2), in AffineForm.corners order
    face = AffineForm(c, r * np.stack([t1, t2], axis=-1))
    np.testing.assert_allclose(p, face.corners(), atol=1e-15)
    # they lie in the tangent plane, √2 r from c
    np.testing.assert_allclose(np.einsum("nkc,nc->nk", p - c[:, None], n), 0.0, atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(p - c[:, None], axis=-1), np.sqrt(2) * r, atol=1e-15)


@SETTINGS
@given(st.integers(0, 2**31 - 1), st.floats(1e-4, 0.01))
def test_clearance_box_covers_the_clearance_sphere(seed, r):
    rng = np.random.default_rng(seed)
    c, n, t1 = random_frames(rng, 5)
    box = clearance_box(c, n, t1, r)
    assert box.n_symbols == 3 and box.batch_shape == (5,)
    np.testing.assert_array_equal(box.center, c)
    np.testing.assert_allclose(box.deviations[..., 0], r * n, atol=1e-16)
    np.testing.assert_allclose(box.deviations[..., 1], r * t1, atol=1e-16)
    np.testing.assert_allclose(box.deviations[..., 2], r * np.cross(n, t1), atol=1e-16)
    # any point of the sphere is c + r (ε · basis) with ε its frame coordinates, |ε_i| <= 1
    v = rng.normal(size=(200, 5, 3))
    v *= rng.random((200, 5, 1)) ** (1 / 3) / np.linalg.norm(v, axis=-1, keepdims=True)
    x = c + r * v
    eps = np.einsum("snc,nck->snk", v, ContactFrame(c, n, t1).basis)
    np.testing.assert_allclose(box.evaluate(eps), x, atol=1e-15)
    assert box.bounds().contains(x, atol=1e-15).all()
    # the interval points are the corners of the face ε1 = 0: the faces ε1 = ∓1 (box corners
    # 0-3 and 4-7, same (ε2, ε3) order) shifted back along the normal
    corners = box.corners()
    p = interval_points(c, n, t1, r)
    np.testing.assert_allclose(corners[:, :4] + r * n[:, None], p, atol=1e-15)
    np.testing.assert_allclose(corners[:, 4:] - r * n[:, None], p, atol=1e-15)


def test_batched_equals_one_by_one_and_broadcasts():
    rng = np.random.default_rng(11)
    c, n, t1 = random_frames(rng, 6)
    r = rng.random(6) * 0.005
    p = interval_points(c.reshape(2, 3, 3), n.reshape(2, 3, 3), t1.reshape(2, 3, 3), r.reshape(2, 3))
    for k in range(6):
        np.testing.assert_array_equal(p.reshape(6, 4, 3)[k], interval_points(c[k], n[k], t1[k], r[k]))
    # one normal and tangent for many points
    q = interval_points(c, n[0], t1[0], 0.001)
    assert q.shape == (6, 4, 3)
    np.testing.assert_allclose(q - c[:, None], np.broadcast_to(q[0] - c[0], (6, 4, 3)), atol=1e-15)
    f = ContactFrame(c[0], n[0], t1[0]).broadcast_to((4,))
    assert f.batch_shape == (4,)


def test_zero_radius_collapses_to_the_contact_point():
    rng = np.random.default_rng(2)
    c, n, t1 = random_frames(rng, 3)
    np.testing.assert_array_equal(interval_points(c, n, t1, 0.0), np.broadcast_to(c[:, None], (3, 4, 3)))
    np.testing.assert_array_equal(clearance_box(c, n, t1, 0.0).bounds().width, 0.0)


def test_contact_frame_is_frozen():
    f = ContactFrame([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    with pytest.raises(ValueError):
        f.point[0] = 1.0
    with pytest.raises(ValueError):
        f.tangent2[0] = 1.0
    with pytest.raises(AttributeError):
        f.point = np.ones(3)  # type: ignore[misc]


def test_bad_input_is_rejected():
    c, n, t = [0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]
    with pytest.raises(InvalidInput, match=r"expected contact point of shape \(\.\.\., 3\), got shape \(2,\)"):
        ContactFrame([0.0, 0.0], n, t)
    with pytest.raises(
        InvalidInput, match=r"expected finite values in pad normal, got \[nan, 0.0, 0.0\] at batch index \(\)"
    ):
        ContactFrame(c, [np.nan, 0.0, 0.0], t)
    with pytest.raises(
        InvalidInput, match=r"expected finite values in contact point, got .*inf.* at batch index \(1,\)"
    ):
        ContactFrame([[0.0, 0.0, 0.0], [np.inf, 0.0, 0.0]], n, t)
    with pytest.raises(InvalidInput, match=r"expected a unit pad normal \(\| \|v\| - 1 \| <= 1e-09\), got \|v\| = 2.0"):
        ContactFrame(c, [2.0, 0.0, 0.0], t)
    with pytest.raises(InvalidInput, match=r"expected a unit tangent t1 .* got \|v\| = 0.0"):
        ContactFrame(c, n, [0.0, 0.0, 0.0])
    with pytest.raises(
        InvalidInput, match=r"expected tangent t1 perpendicular to the pad normal .* got \|n . t1\| = 0.6"
    ):
        ContactFrame(c, n, [0.6, 0.0, 0.8])
    with pytest.raises(InvalidInput, match=r"broadcastable shapes, got \(2, 3\), \(3,\) and \(4, 3\)"):
        ContactFrame(np.zeros((2, 3)), n, np.tile(t, (4, 1)))
    with pytest.raises(InvalidInput, match=r"expected a finite clearance radius >= 0 \[m\], got -0.001"):
        interval_points(c, n, t, -0.001)
    with pytest.raises(InvalidInput, match=r"expected a finite clearance radius >= 0 \[m\], got nan"):
        clearance_box(c, n, t, np.nan)
    with pytest.raises(InvalidInput, match=r"expected a finite clearance radius >= 0 \[m\], got inf at index \(1,\)"):
        interval_points(c, n, t, [0.0, np.inf])
    with pytest.raises(
        InvalidInput, match=r"expected a clearance radius broadcastable to the batch shape \(2,\), got shape \(3,\)"
    ):
        interval_points(np.zeros((2, 3)), n, t, [0.1, 0.2, 0.3])
    with pytest.raises(InvalidInput, match=r"expected clearance radius as a real number \[m\], got 'big'"):
        interval_points(c, n, t, "big")
