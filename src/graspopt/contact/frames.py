"""The soft fingertip contact: a spherical joint with clearance (model.md, paper section II).

The true contact point lies somewhere in a sphere of radius r (the clearance radius [m])
about the nominal contact point c, the far end of the distal link L4. Its affine-arithmetic
cover is the box

    c + r (ε1 n + ε2 t1 + ε3 t2),   ε ∈ [−1, 1]^3,

in the contact frame, and the paper's four "interval values" of a fingertip are the corners
of the box face in the tangent plane (ε1 = 0): c ± r t1 ± r t2.

Contact frame, all vectors in the world frame W:

- ``n`` the pad normal: unit, perpendicular to L4 in the finger plane, pointing from the
  fingertip at the object;
- ``t1`` unit, in the finger plane, along the distal link L4 (from joint 4 towards the tip),
  so ``t1 ⟂ n``;
- ``t2 = n × t1``, normal to the finger plane; ``(t1, t2, n)`` is right-handed.

For the prototype's finger A at θ = 0 (``n = +x``, ``t1 = +z``) this gives ``t2 = −y``.

Corner order of :func:`interval_points` (fixed, :data:`CORNER_SIGNS`): corner ``j`` has
signs ``(s1, s2)`` on ``(t1, t2)`` equal to the binary digits of ``j`` (0 → −, 1 → +, the
t1 sign most significant)::

    j = 0: c − r t1 − r t2
    j = 1: c − r t1 + r t2
    j = 2: c + r t1 − r t2
    j = 3: c + r t1 + r t2

which is the order of :meth:`graspopt.contact.affine.AffineForm.corners` for the face's form
``c + r (ε2 t1 + ε3 t2)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidInput
from .affine import AffineForm

__all__ = [
    "CORNER_SIGNS",
    "UNIT_TOLERANCE",
    "ContactFrame",
    "clearance_box",
    "interval_points",
]

#: Signs ``(s1, s2)`` on ``(t1, t2)`` of the four interval points, in corner order.
CORNER_SIGNS = np.array([[-1.0, -1.0], [-1.0, 1.0], [1.0, -1.0], [1.0, 1.0]])
CORNER_SIGNS.setflags(write=False)

#: Tolerance on ``| |n| − 1 |``, ``| |t1| − 1 |`` and ``|n · t1|`` (dimensionless).
#: Chosen: unit vectors from forward kinematics are unit to ~1e-15; 1e-9 still rejects a
#: vector that was never normalised (a raw cross product, a direction in millimetres) and a
#: tangent that is not perpendicular to the normal.
UNIT_TOLERANCE = 1e-9


def _index_text(shape: tuple[int, ...], flat: int) -> str:
    return str(tuple(int(i) for i in np.unravel_index(flat, shape))) if shape else "()"


def as_vectors(name: str, value: ArrayLike) -> np.ndarray:
    """``value`` as a finite float64 array of 3-vectors, shape ``(..., 3)``.

    Raises:
        InvalidInput: On a wrong shape or a non-finite entry; the message names ``name``.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInput(f"expected {name} as an array of shape (..., 3), got {value!r}") from exc
    if arr.ndim < 1 or arr.shape[-1] != 3:
        raise InvalidInput(f"expected {name} of shape (..., 3), got shape {arr.shape}")
    if not np.isfinite(arr).all():
        finite = np.isfinite(arr).all(axis=-1)
        flat = int(np.argmin(finite.ravel()))
        where = _index_text(finite.shape, flat)
        raise InvalidInput(
            f"expected finite values in {name}, got {arr.reshape(-1, 3)[flat].tolist()} at batch index {where}"
        )
    return arr


def as_batch_scalar(name: str, value: ArrayLike, *, positive: bool, unit: str) -> np.ndarray:
    """``value`` as a finite float64 array (any shape), ``> 0`` or ``>= 0``.

    Raises:
        InvalidInput: On a non-real, non-finite or out-of-range entry.
    """
    if type(value) is float and (value > 0.0 if positive else value >= 0.0) and value < math.inf:
        return np.asarray(value)  # a valid plain float: the checks below in one comparison
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInput(f"expected {name} as a real number [{unit}], got {value!r}") from exc
    bad = ~(arr > 0.0) if positive else ~(arr >= 0.0)
    bad |= ~np.isfinite(arr)
    if bad.any():
        flat = int(np.argmax(bad.ravel()))
        rel = "> 0" if positive else ">= 0"
        at = f" at index {_index_text(arr.shape, flat)}" if arr.ndim else ""
        raise InvalidInput(f"expected a finite {name} {rel} [{unit}], got {float(arr.ravel()[flat])!r}{at}")
    return arr


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.einsum("...i,...i->...", a, b)


def _check_unit(name: str, v: np.ndarray) -> None:
    # | |v|² − 1 | <= 2 tol is | |v| − 1 | <= tol to first order; the message gives |v| itself
    bad = ~(np.abs(_dot(v, v) - 1.0) <= 2.0 * UNIT_TOLERANCE)
    if np.any(bad):
        flat = int(np.argmax(np.ravel(bad)))
        norm = np.linalg.norm(v.reshape(-1, 3)[flat])
        raise InvalidInput(
            f"expected a unit {name} (| |v| - 1 | <= {UNIT_TOLERANCE:g}), got "
            f"|v| = {float(norm)!r} at batch index {_index_text(v.shape[:-1], flat)}"
        )


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    np.subtract(a1 * b2, a2 * b1, out=out[..., 0])
    np.subtract(a2 * b0, a0 * b2, out=out[..., 1])
    np.subtract(a0 * b1, a1 * b0, out=out[..., 2])
    return out


def _readonly(a: np.ndarray) -> np.ndarray:
    out = np.array(a, dtype=float, copy=True)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class ContactFrame:
    """The frame of a fingertip contact in the world frame, vectorised over a batch.

    Inputs broadcast against each other to one batch shape; ``tangent2`` is derived.

    Attributes:
        point: Nominal contact point c, centre of the clearance sphere, ``(..., 3)`` [m], W.
        normal: Unit pad normal n, pointing at the object, ``(..., 3)``, W.
        tangent1: Unit tangent t1 ⟂ n, in the finger plane along the distal link,
            ``(..., 3)``, W.
        tangent2: ``t2 = n × t1``, ``(..., 3)``, W (derived, not an argument).

    Raises:
        InvalidInput: On a wrong shape, a non-finite entry, a normal or tangent that is not
            unit, or ``|n · t1| > UNIT_TOLERANCE``.
    """

    point: np.ndarray
    normal: np.ndarray
    tangent1: np.ndarray
    tangent2: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        c = as_vectors("contact point", self.point)
        n = as_vectors("pad normal", self.normal)
        t1 = as_vectors("tangent t1", self.tangent1)
        try:
            c, n, t1 = np.broadcast_arrays(c, n, t1)
        except ValueError as exc:
            raise InvalidInput(
                f"expected contact point, normal and tangent of broadcastable shapes, got "
                f"{c.shape}, {n.shape} and {t1.shape}"
            ) from exc
        _check_unit("pad normal", n)
        _check_unit("tangent t1", t1)
        cos = np.abs(_dot(n, t1))
        bad = ~(cos <= UNIT_TOLERANCE)
        if np.any(bad):
            flat = int(np.argmax(np.ravel(bad)))
            raise InvalidInput(
                f"expected tangent t1 perpendicular to the pad normal (|n . t1| <= "
                f"{UNIT_TOLERANCE:g}), got |n . t1| = {float(np.ravel(cos)[flat])!r} at batch "
                f"index {_index_text(cos.shape, flat)}"
            )
        object.__setattr__(self, "point", _readonly(c))
        object.__setattr__(self, "normal", _readonly(n))
        object.__setattr__(self, "tangent1", _readonly(t1))
        t2 = _cross(n, t1)
        t2.setflags(write=False)
        object.__setattr__(self, "tangent2", t2)

    @classmethod
    def _trusted(
        cls, point: np.ndarray, normal: np.ndarray, tangent1: np.ndarray, tangent2: np.ndarray
    ) -> ContactFrame:
        """Build from arrays already checked (e.g. stacked from checked frames)."""
        obj = object.__new__(cls)
        given = {"point": point, "normal": normal, "tangent1": tangent1, "tangent2": tangent2}
        for name, a in given.items():
            arr = np.asarray(a, dtype=float)
            if arr.flags.writeable:
                arr = _readonly(arr)
            object.__setattr__(obj, name, arr)
        return obj

    @property
    def batch_shape(self) -> tuple[int, ...]:
        """The batch shape (``point.shape[:-1]``)."""
        return self.point.shape[:-1]

    @property
    def basis(self) -> np.ndarray:
        """The rotation from the contact frame to W, columns ``(n, t1, t2)``, ``(..., 3, 3)``."""
        return np.stack([self.normal, self.tangent1, self.tangent2], axis=-1)

    def broadcast_to(self, batch_shape: tuple[int, ...]) -> ContactFrame:
        """The same frame(s) broadcast to ``batch_shape``."""
        try:
            arrays = [
                np.broadcast_to(a, tuple(batch_shape) + (3,))
                for a in (self.point, self.normal, self.tangent1, self.tangent2)
            ]
        except ValueError as exc:
            raise InvalidInput(
                f"expected a batch shape the contact frame {self.batch_shape} broadcasts to, got {tuple(batch_shape)}"
            ) from exc
        return ContactFrame._trusted(*arrays)

    def clearance_box(self, radius: ArrayLike) -> AffineForm:
        """The affine cover ``c + r (ε1 n + ε2 t1 + ε3 t2)`` of the clearance sphere.

        Args:
            radius: Clearance radius r >= 0 [m], a number or an array broadcastable to
                :attr:`batch_shape`.

        Returns:
            A vector-valued :class:`~graspopt.contact.affine.AffineForm` with 3 noise symbols, in this
            order: ε1 along n, ε2 along t1, ε3 along t2; batch shape = broadcast batch shape.
        """
        r = as_batch_scalar("clearance radius", radius, positive=False, unit="m")
        try:
            dev = r[..., None, None] * self.basis
        except ValueError as exc:
            raise InvalidInput(
                f"expected a clearance radius broadcastable to the batch shape {self.batch_shape}, got shape {r.shape}"
            ) from exc
        center = np.broadcast_to(self.point, dev.shape[:-1])
        return AffineForm(center, dev)

    def interval_points(self, radius: ArrayLike) -> np.ndarray:
        """The four interval values ``c ± r t1 ± r t2``, in :data:`CORNER_SIGNS` order.

        Args:
            radius: Clearance radius r >= 0 [m], a number or an array broadcastable to
                :attr:`batch_shape`.

        Returns:
            Array ``batch + (4, 3)`` [m], world frame.
        """
        r = as_batch_scalar("clearance radius", radius, positive=False, unit="m")
        try:
            shape = np.broadcast_shapes(self.batch_shape, r.shape)
        except ValueError as exc:
            raise InvalidInput(
                f"expected a clearance radius broadcastable to the batch shape {self.batch_shape}, got shape {r.shape}"
            ) from exc
        return _corner_points(self.point, self.tangent1, self.tangent2, r, shape)


def _corner_points(
    c: np.ndarray,
    t1: np.ndarray,
    t2: np.ndarray,
    r: np.ndarray,
    shape: tuple[int, ...],
    out: np.ndarray | None = None,
) -> np.ndarray:
    """``c + r (s1 t1 + s2 t2)`` for the four :data:`CORNER_SIGNS`, shape ``shape + (4, 3)``."""
    rr = np.asarray(r)[..., None]
    rt1 = rr * t1
    rt2 = rr * t2
    lo = c - rt1
    hi = c + rt1
    if out is None:
        out = np.empty(np.broadcast_shapes(tuple(shape), lo.shape[:-1], rt2.shape[:-1]) + (4, 3))
    np.subtract(lo, rt2, out=out[..., 0, :])  # (-, -)
    np.add(lo, rt2, out=out[..., 1, :])  # (-, +)
    np.subtract(hi, rt2, out=out[..., 2, :])  # (+, -)
    np.add(hi, rt2, out=out[..., 3, :])  # (+, +)
    return out


def clearance_box(point: ArrayLike, normal: ArrayLike, tangent1: ArrayLike, radius: ArrayLike) -> AffineForm:
    """The affine cover of a soft contact's clearance sphere, ``c + r (ε1 n + ε2 t1 + ε3 t2)``.

    Args:
        point: Contact point c, ``(..., 3)`` [m], world frame.
        normal: Unit pad normal n, ``(..., 3)``, world frame.
        tangent1: Unit tangent t1 ⟂ n along the distal link, ``(..., 3)``, world frame.
        radius: Clearance radius r >= 0 [m], number or array broadcastable to the batch.

    Returns:
        See :meth:`ContactFrame.clearance_box`.

    Raises:
        InvalidInput: See :class:`ContactFrame`; also for ``r < 0`` or a non-finite r.
    """
    return ContactFrame(point, normal, tangent1).clearance_box(radius)


def interval_points(point: ArrayLike, normal: ArrayLike, tangent1: ArrayLike, radius: ArrayLike) -> np.ndarray:
    """The four interval values ``c ± r t1 ± r t2`` of a fingertip, ``(..., 4, 3)`` [m].

    Corner order: see the module docstring (:data:`CORNER_SIGNS`).

    Args:
        point: Contact point c, ``(..., 3)`` [m], world frame.
        normal: Unit pad normal n, ``(..., 3)``, world frame.
        tangent1: Unit tangent t1 ⟂ n along the distal link, ``(..., 3)``, world frame.
        radius: Clearance radius r >= 0 [m], number or array broadcastable to the batch.

    Raises:
        InvalidInput: See :class:`ContactFrame`; also for ``r < 0`` or a non-finite r.
    """
    return ContactFrame(point, normal, tangent1).interval_points(radius)
