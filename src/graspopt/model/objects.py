"""Grasped objects and their small rigid displacements (model.md, "Units and frames").

The object frame O has its origin at the object's centre of mass m and axes parallel to the
world frame W at the start. A :class:`Displacement` acts in O: its rotation turns about the
centre of mass with world-parallel axes, its translation is world-parallel. A point p fixed
to the object moves to ``m + R (p − m) + t``, and the centre of mass to ``m + t``.
"""

from __future__ import annotations

import copy
from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from .. import checks
from ..errors import InvalidInput

__all__ = ["MAX_OBJECT_SIZE", "MAX_TRANSLATION", "Cube", "Displacement", "GraspedObject", "Sphere", "parse_object"]

#: Largest object size (sphere diameter, cube edge) [m] and largest displacement translation
#: [m]: a hand holds objects of centimetres and moves them by millimetres (the paper's 70 mm
#: sphere, 15–20 mm tasks); 1 m is far beyond any hand, and a value over it is a unit slip
#: (millimetres given as metres) until proven otherwise. The error says so.
MAX_OBJECT_SIZE = 1.0
MAX_TRANSLATION = 1.0


def _vector3(name: str, value: object) -> np.ndarray:
    arr = checks.array(name, value, "3 finite values")
    if arr.shape != (3,) or not np.isfinite(arr).all():
        raise InvalidInput(f"{name}: expected 3 finite values, got {value!r}")
    return arr


def _points(name: str, value: object) -> np.ndarray:
    arr = checks.array(name, value, "points (..., 3) [m]")
    if arr.ndim == 0 or arr.shape[-1] != 3 or not np.isfinite(arr).all():
        raise InvalidInput(f"{name}: expected finite points of shape (..., 3) [m], got shape {arr.shape}")
    return arr


def _size(name: str, value: object) -> float:
    v = checks.positive(name, value, "m")
    if v > MAX_OBJECT_SIZE:
        raise checks.too_large(name, v, MAX_OBJECT_SIZE, "limit of a grasped object (MAX_OBJECT_SIZE)")
    return v


@dataclass(frozen=True, kw_only=True)
class GraspedObject(ABC):
    """A grasped object (abstract): its centre of mass at the start, world frame [m]."""

    com: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def moved_to(self, com: object) -> GraspedObject:
        """The same object with its centre of mass at ``com`` [m]."""
        return type(self)(**{**self.__dict__, "com": _vector3("com", com)})

    def _moved_trusted(self, com: np.ndarray) -> GraspedObject:
        """:meth:`moved_to` for a ``com`` (3,) the caller made finite, the other fields not checked again.

        For the planner, which moves its validated object at every step of a plan with a load
        (a :class:`Cube` re-checks its rotation matrix in ``__post_init__``).
        """
        obj = copy.copy(self)
        object.__setattr__(obj, "com", com)
        return obj

    @property
    @abstractmethod
    def half_width(self) -> float:
        """Distance from the centre of mass to the surface along a world axis [m]."""

    @abstractmethod
    def surface_distance(self, points: object) -> np.ndarray:
        """Signed distance of world points ``(..., 3)`` to the surface at the start [m]."""

    @property
    @abstractmethod
    def label(self) -> str:
        """Short label, e.g. ``"sphere 70 mm"``."""


@dataclass(frozen=True, kw_only=True)
class Sphere(GraspedObject):
    """A sphere of ``diameter`` [m] (at most :data:`MAX_OBJECT_SIZE`), centre of mass at its centre."""

    diameter: float = 0.070  # the paper's 70 mm sphere (sec. IV)

    def __post_init__(self) -> None:
        object.__setattr__(self, "diameter", _size("diameter", self.diameter))
        object.__setattr__(self, "com", _vector3("com", self.com))

    @property
    def half_width(self) -> float:  # noqa: D102
        return 0.5 * self.diameter

    def surface_distance(self, points: object) -> np.ndarray:  # noqa: D102
        p = _points("points", points)
        return np.linalg.norm(p - self.com, axis=-1) - 0.5 * self.diameter

    @property
    def label(self) -> str:  # noqa: D102
        return f"sphere {1e3 * self.diameter:g} mm"


@dataclass(frozen=True, kw_only=True)
class Cube(GraspedObject):
    """A cube of edge ``size`` [m] (at most :data:`MAX_OBJECT_SIZE`).

    ``rotation`` maps the cube's axes to the world frame at the start (default: faces parallel
    to the world axes, the paper's cube); grasp synthesis may turn it.
    """

    size: float = 0.070  # the paper's 70 mm cube (sec. IV-B)
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))

    def __post_init__(self) -> None:
        object.__setattr__(self, "size", _size("size", self.size))
        object.__setattr__(self, "com", _vector3("com", self.com))
        rot = np.asarray(self.rotation, dtype=float)
        if rot.shape != (3, 3) or not np.isfinite(rot).all():
            raise InvalidInput(f"rotation: expected a finite 3x3 rotation matrix, got {self.rotation!r}")
        if not (np.allclose(rot.T @ rot, np.eye(3), atol=1e-9) and np.linalg.det(rot) > 0):
            raise InvalidInput(f"rotation: expected a rotation matrix (orthonormal, det +1), got {rot.tolist()}")
        object.__setattr__(self, "rotation", rot)

    @property
    def half_width(self) -> float:  # noqa: D102
        return 0.5 * self.size

    def surface_distance(self, points: object) -> np.ndarray:  # noqa: D102
        d = np.abs((_points("points", points) - self.com) @ self.rotation) - 0.5 * self.size
        outside = np.linalg.norm(np.maximum(d, 0.0), axis=-1)
        return outside + np.minimum(np.max(d, axis=-1), 0.0)

    @property
    def label(self) -> str:  # noqa: D102
        return f"cube {1e3 * self.size:g} mm"


def parse_object(text: str) -> GraspedObject:
    """Parse ``"sphere:70"`` / ``"cube:70"`` (size in millimetres) into an object."""
    kind, _, size = text.partition(":")
    kinds = {"sphere": Sphere, "cube": Cube}
    if kind not in kinds:
        raise InvalidInput(f"object: expected 'sphere:SIZE_MM' or 'cube:SIZE_MM', got {text!r}")
    try:
        value = float(size) if size else 70.0
    except ValueError:
        raise InvalidInput(f"object: expected a size in mm after ':', got {size!r}") from None
    if not (np.isfinite(value) and value > 0.0):
        raise InvalidInput(f"object: expected a finite size > 0 mm after ':', got {size!r} in {text!r}")
    if value > 1000.0:  # 1 m: far beyond any hand; checked here so that the message speaks mm
        raise InvalidInput(f"object: expected a size of at most 1000 mm after ':', got {size!r} in {text!r}")
    return Sphere(diameter=value / 1000.0) if kind == "sphere" else Cube(size=value / 1000.0)


@dataclass(frozen=True)
class Displacement:
    """A rigid displacement of the object in its frame O.

    Attributes:
        translation: World-parallel translation of the centre of mass [m], at most
            :data:`MAX_TRANSLATION` long.
        rotation_vector: Rotation about the centre of mass, axis × angle, world-parallel
            axes [rad] (right-handed: a positive angle about +y turns +z towards +x).
    """

    translation: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rotation_vector: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        object.__setattr__(self, "translation", _vector3("translation", self.translation))
        object.__setattr__(self, "rotation_vector", _vector3("rotation_vector", self.rotation_vector))
        length = float(np.linalg.norm(self.translation))
        if length > MAX_TRANSLATION:
            raise checks.too_large(
                "translation", length, MAX_TRANSLATION, "limit of an in-hand displacement (MAX_TRANSLATION)"
            )

    @classmethod
    def from_axis_angle(cls, axis: object, angle: float, translation: object = (0.0, 0.0, 0.0)) -> Displacement:
        """A rotation by ``angle`` [rad] about the unit ``axis`` plus a translation [m]."""
        a = _vector3("axis", axis)
        norm = float(np.linalg.norm(a))
        if norm == 0.0:
            raise InvalidInput("axis: expected a non-zero vector, got (0, 0, 0)")
        turn = checks.real("angle", angle, "rad")
        return cls(translation=_vector3("translation", translation), rotation_vector=a / norm * turn)

    @property
    def rotation(self) -> np.ndarray:
        """The rotation matrix R (3, 3)."""
        return np.array(pin.exp3(self.rotation_vector))

    @property
    def angle(self) -> float:
        """Rotation angle [rad]."""
        return float(np.linalg.norm(self.rotation_vector))

    def fraction(self, s: float) -> Displacement:
        """The displacement scaled by ``s`` along its screw-free path (t s, θ s); s ∈ [0, 1] on the path."""
        s = checks.real("s", s)
        return Displacement(self.translation * s, self.rotation_vector * s)

    def apply(self, points: object, com: object) -> np.ndarray:
        """Move object-fixed world points ``(..., 3)`` with the object whose COM is ``com``."""
        p = _points("points", points)
        m = _vector3("com", com)
        return m + (p - m) @ self.rotation.T + self.translation
