"""Grasped objects and displacements, against independent formulas written here."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspopt.errors import InvalidInput
from graspopt.model.objects import Cube, Displacement, Sphere, parse_object

from helpers import rodrigues

SETTINGS = settings(derandomize=True, max_examples=60, deadline=None)

small = st.floats(-0.05, 0.05, allow_nan=False)
angle = st.floats(-math.pi + 1e-3, math.pi - 1e-3, allow_nan=False)
vec3 = st.tuples(small, small, small).map(np.array)
rotvec = st.tuples(st.floats(-1.5, 1.5), st.floats(-1.5, 1.5), st.floats(-1.5, 1.5)).map(np.array)


# ----------------------------------------------------------------------------- Displacement
@SETTINGS
@given(t=vec3, w=rotvec, com=vec3, pts=st.lists(vec3, min_size=1, max_size=5))
def test_apply_matches_rodrigues(t, w, com, pts) -> None:
    d = Displacement(translation=t, rotation_vector=w)
    p = np.array(pts)
    R = rodrigues(w)
    expected = np.array([com + R @ (x - com) + t for x in p])
    np.testing.assert_allclose(d.apply(p, com), expected, atol=1e-14)
    np.testing.assert_allclose(d.rotation, R, atol=1e-14)
    assert d.angle == pytest.approx(float(np.linalg.norm(w)), abs=1e-15)
    # The COM itself only translates; distances between object points are kept.
    np.testing.assert_allclose(d.apply(com, com), com + t, atol=1e-15)
    q = d.apply(p, com)
    np.testing.assert_allclose(
        np.linalg.norm(q[:, None] - q[None], axis=-1), np.linalg.norm(p[:, None] - p[None], axis=-1), atol=1e-14
    )


def test_rotation_sense_positive_about_y_turns_z_to_x() -> None:
    com = np.array([0.1, -0.2, 0.3])
    d = Displacement(rotation_vector=(0.0, math.pi / 2, 0.0))
    np.testing.assert_allclose(d.apply(com + [0.0, 0.0, 1.0], com), com + [1.0, 0.0, 0.0], atol=1e-15)
    # and against a hand-made matrix of a turn about y
    c, s = math.cos(0.3), math.sin(0.3)
    Ry = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    np.testing.assert_allclose(Displacement(rotation_vector=(0.0, 0.3, 0.0)).rotation, Ry, atol=1e-15)
    np.testing.assert_allclose(np.array(pin.exp3(np.array([0.0, 0.3, 0.0]))), Ry, atol=1e-15)


@SETTINGS
@given(t=vec3, w=rotvec)
def test_fraction_one_is_the_displacement_and_zero_the_identity(t, w) -> None:
    d = Displacement(t, w)
    one, zero = d.fraction(1.0), d.fraction(0.0)
    np.testing.assert_array_equal(one.translation, d.translation)
    np.testing.assert_array_equal(one.rotation_vector, d.rotation_vector)
    p = np.array([[0.01, 0.02, -0.03], [0.0, 0.0, 0.1]])
    np.testing.assert_allclose(zero.apply(p, [0.0, 0.0, 0.05]), p, atol=0.0)


@SETTINGS
@given(t=vec3, w=rotvec, com=vec3, a=st.floats(0.0, 1.0), b=st.floats(0.0, 1.0))
def test_fractions_compose(t, w, com, a, b) -> None:
    """Coaxial fractions compose: move by a, then by b from the moved COM, is a + b."""
    d = Displacement(t, w)
    p = com + np.array([[0.035, 0.0, 0.0], [-0.01, 0.02, 0.03]])
    first = d.fraction(a).apply(p, com)
    both = d.fraction(b).apply(first, com + a * t)
    np.testing.assert_allclose(both, d.fraction(a + b).apply(p, com), atol=1e-14)


@SETTINGS
@given(t=vec3, w=rotvec, com=vec3)
def test_inverse_displacement_undoes(t, w, com) -> None:
    d = Displacement(t, w)
    p = com + np.array([[0.035, 0.0, 0.0], [0.0, -0.02, 0.01]])
    back = Displacement(-t, -w).apply(d.apply(p, com), com + t)
    np.testing.assert_allclose(back, p, atol=1e-14)


def test_from_axis_angle_normalises_the_axis() -> None:
    d = Displacement.from_axis_angle((0.0, 3.0, 4.0), 0.5, translation=(0.001, 0.0, 0.0))
    np.testing.assert_allclose(d.rotation_vector, [0.0, 0.3, 0.4], atol=1e-16)
    np.testing.assert_allclose(d.translation, [0.001, 0.0, 0.0])
    assert d.angle == pytest.approx(0.5, abs=1e-15)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"translation": (0.0, 0.0)}, r"translation: expected 3 finite values"),
        ({"translation": (0.0, math.nan, 0.0)}, r"translation: expected 3 finite values"),
        ({"rotation_vector": (0.0, 0.0, math.inf)}, r"rotation_vector: expected 3 finite values"),
        ({"rotation_vector": [[0.0, 0.0, 0.0]]}, r"rotation_vector: expected 3 finite values"),
    ],
)
def test_displacement_rejects_bad_vectors(kwargs, match) -> None:
    with pytest.raises(InvalidInput, match=match):
        Displacement(**kwargs)


def test_from_axis_angle_rejects_a_zero_axis_and_apply_a_bad_com() -> None:
    with pytest.raises(InvalidInput, match=r"axis: expected a non-zero vector"):
        Displacement.from_axis_angle((0.0, 0.0, 0.0), 0.1)
    with pytest.raises(InvalidInput, match=r"com: expected 3 finite values"):
        Displacement().apply([0.0, 0.0, 0.0], (0.0, 0.0))


def test_displacement_is_frozen() -> None:
    with pytest.raises(dataclasses.FrozenInstanceError):
        Displacement().translation = np.ones(3)  # type: ignore[misc]


# ----------------------------------------------------------------------------- parse_object
@pytest.mark.parametrize(
    ("text", "kind", "size"),
    [("sphere:70", Sphere, 0.070), ("cube:70", Cube, 0.070), ("cube:35.5", Cube, 0.0355), ("sphere", Sphere, 0.070)],
)
def test_parse_object_good(text, kind, size) -> None:
    obj = parse_object(text)
    assert type(obj) is kind
    assert obj.half_width == pytest.approx(size / 2, abs=1e-15)
    np.testing.assert_array_equal(obj.com, np.zeros(3))
    assert obj.label == f"{kind.__name__.lower()} {1e3 * size:g} mm"


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("ball:70", r"object: expected 'sphere:SIZE_MM' or 'cube:SIZE_MM', got 'ball:70'"),
        ("", r"object: expected 'sphere:SIZE_MM'"),
        ("sphere:abc", r"object: expected a size in mm after ':', got 'abc'"),
        # sizes are typed in mm, so the message speaks mm
        ("cube:-5", r"object: expected a finite size > 0 mm after ':', got '-5' in 'cube:-5'"),
        ("sphere:0", r"object: expected a finite size > 0 mm after ':', got '0'"),
        ("sphere:nan", r"object: expected a finite size > 0 mm after ':', got 'nan'"),
        ("sphere:inf", r"object: expected a finite size > 0 mm after ':', got 'inf'"),
    ],
)
def test_parse_object_bad(text, match) -> None:
    with pytest.raises(InvalidInput, match=match):
        parse_object(text)


# ----------------------------------------------------------------------------- surfaces
def cube_sdf(p: np.ndarray, com: np.ndarray, half: float) -> np.ndarray:
    """Outside: distance to the nearest point of the box (clip); inside: −distance to the nearest face."""
    p = np.atleast_2d(p)
    out = np.empty(len(p))
    for i, x in enumerate(p):
        nearest = np.clip(x, com - half, com + half)
        if np.any(nearest != x):
            out[i] = np.linalg.norm(x - nearest)
        else:
            out[i] = -np.min(half - np.abs(x - com))
    return out


@SETTINGS
@given(
    com=vec3,
    pts=st.lists(st.tuples(st.floats(-0.1, 0.1), st.floats(-0.1, 0.1), st.floats(-0.1, 0.1)), min_size=1, max_size=8),
)
def test_cube_surface_distance_against_clip(com, pts) -> None:
    cube = Cube(size=0.07, com=com)
    p = com + np.array(pts)
    np.testing.assert_allclose(cube.surface_distance(p), cube_sdf(p, com, 0.035), atol=1e-15)


def test_cube_and_sphere_surface_distance_at_known_points() -> None:
    com = np.array([0.0, 0.0, 0.1])
    cube, sphere = Cube(size=0.07, com=com), Sphere(diameter=0.07, com=com)
    face, edge, corner = com + [0.035, 0.0, 0.0], com + [0.035, 0.035, 0.0], com + [0.035, 0.035, 0.035]
    assert float(cube.surface_distance(face)) == pytest.approx(0.0, abs=1e-16)
    assert float(cube.surface_distance(corner)) == pytest.approx(0.0, abs=1e-16)
    assert float(cube.surface_distance(com)) == pytest.approx(-0.035, abs=1e-16)
    assert float(cube.surface_distance(corner + [0.003, 0.004, 0.0])) == pytest.approx(0.005, abs=1e-15)
    assert float(sphere.surface_distance(face)) == pytest.approx(0.0, abs=1e-16)
    assert float(sphere.surface_distance(edge)) == pytest.approx(0.035 * (math.sqrt(2) - 1), abs=1e-15)
    assert float(sphere.surface_distance(com)) == pytest.approx(-0.035, abs=1e-16)
    np.testing.assert_allclose(sphere.surface_distance(np.array([face, com])), [0.0, -0.035], atol=1e-16)


def test_moved_to_keeps_the_size() -> None:
    s = Sphere(diameter=0.05).moved_to((0.0, 0.0, 0.2))
    assert isinstance(s, Sphere) and s.diameter == 0.05
    np.testing.assert_array_equal(s.com, [0.0, 0.0, 0.2])
    with pytest.raises(InvalidInput, match=r"com: expected 3 finite values"):
        Cube().moved_to((0.0, math.nan, 0.0))


@pytest.mark.parametrize("bad", [0.0, -0.07, math.nan, math.inf])
def test_bad_sizes(bad) -> None:
    with pytest.raises(InvalidInput, match=r"diameter: expected a finite value > 0 \[m\]"):
        Sphere(diameter=bad)
    with pytest.raises(InvalidInput, match=r"size: expected a finite value > 0 \[m\]"):
        Cube(size=bad)
