"""Interval and affine arithmetic on numpy arrays, small and exact for linear maps.

Two value types, both frozen and elementwise-vectorised over leading batch dimensions:

- :class:`Interval`: a box ``[lo, hi]`` per array element (a 3-vector interval is a box in
  space). Operations are the classic interval ones; they over-approximate when a quantity
  appears more than once ("dependency problem") and when a box is rotated ("wrapping").
- :class:`AffineForm`: ``x = x0 + Σ_i x_i ε_i`` with noise symbols ``ε_i ∈ [−1, 1]``
  shared between forms. Forms built from the same symbols stay correlated: ``x − x`` is
  exactly zero, and a linear map (a rotation, say) maps the form exactly, keeping its noise
  symbols, so rotating a box and rotating it back gives the same box. ``bounds()`` gives the
  tightest :class:`Interval` that contains every point of the form.

Only affine operations are provided (add, subtract, scale, linear map, translate); they are
exact, so no rounding-error symbols are needed beyond float64 round-off. Units are whatever
the caller's are (the library uses metres).

Array layout of an :class:`AffineForm`: ``center`` has shape ``batch + value`` and
``deviations`` shape ``batch + value + (k,)``, the noise-symbol axis last. ``value`` is
``(d,)`` for a vector-valued form (``value_ndim=1``, the default, e.g. points in space) and
``()`` for a scalar-valued one (``value_ndim=0``). Noise symbol ``i`` is
``deviations[..., i]`` in every form: adding forms with different ``k`` pads the shorter one
with zero deviations.

Corner order (:meth:`AffineForm.corners`, :func:`sign_patterns`): corner ``j`` has the signs
of the binary digits of ``j``, the first noise symbol most significant, ``−1`` for a 0 bit —
the order of ``itertools.product((-1, 1), repeat=k)``. For ``k = 2``:
``(−,−), (−,+), (+,−), (+,+)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidInput

__all__ = ["MAX_CORNER_SYMBOLS", "AffineForm", "Interval", "sign_patterns"]

#: Largest number of noise symbols :meth:`AffineForm.corners` enumerates (2**k corners).
MAX_CORNER_SYMBOLS = 16

#: Tolerance on ``R^T R = I`` and ``det R = 1`` in :meth:`AffineForm.rotate` (dimensionless).
#: Chosen: rotations composed from FK are orthonormal to ~1e-15; 1e-9 rejects a matrix that
#: is not a rotation (a scaled one, a reflection) while allowing upstream float noise.
ROTATION_TOLERANCE = 1e-9


def _frozen(a: np.ndarray) -> np.ndarray:
    """A read-only float64 copy of ``a``."""
    out = np.array(a, dtype=float, copy=True)
    out.setflags(write=False)
    return out


def _finite_array(name: str, value: ArrayLike) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInput(f"expected {name} as an array of real numbers, got {value!r}") from exc
    if not np.all(np.isfinite(arr)):
        where = tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0])
        raise InvalidInput(f"expected finite values in {name}, got {float(arr[where])!r} at index {where}")
    return arr


def sign_patterns(k: int) -> np.ndarray:
    """The ``2**k`` sign vectors of the noise cube's corners, in the documented order.

    Args:
        k: Number of noise symbols, ``0 <= k <=`` :data:`MAX_CORNER_SYMBOLS`.

    Returns:
        Array ``(2**k, k)`` of ``±1.0``; row ``j`` holds the signs of ``j``'s binary digits,
        the first symbol most significant (``itertools.product((-1, 1), repeat=k)``).

    Raises:
        InvalidInput: If ``k`` is out of range.
    """
    if not isinstance(k, (int, np.integer)) or not 0 <= k <= MAX_CORNER_SYMBOLS:
        raise InvalidInput(f"expected a number of noise symbols in [0, {MAX_CORNER_SYMBOLS}], got {k!r}")
    j = np.arange(2**k)[:, None]
    bits = (j >> np.arange(k - 1, -1, -1)[None, :]) & 1
    return (2.0 * bits - 1.0).reshape(2**k, k)


@dataclass(frozen=True, eq=False)
class Interval:
    """Elementwise closed intervals ``[lo, hi]``; a ``(..., 3)`` interval is a box in space.

    Attributes:
        lo: Lower bounds, any shape (same unit as the quantity).
        hi: Upper bounds, same shape as ``lo`` after broadcasting, ``hi >= lo``.

    Raises:
        InvalidInput: On non-finite bounds or ``lo > hi`` anywhere.
    """

    lo: np.ndarray
    hi: np.ndarray

    def __post_init__(self) -> None:
        lo = _finite_array("Interval.lo", self.lo)
        hi = _finite_array("Interval.hi", self.hi)
        try:
            lo, hi = np.broadcast_arrays(lo, hi)
        except ValueError as exc:
            raise InvalidInput(
                f"expected Interval.lo and Interval.hi of broadcastable shapes, got {lo.shape} and {hi.shape}"
            ) from exc
        if np.any(lo > hi):
            where = tuple(int(i) for i in np.argwhere(lo > hi)[0])
            raise InvalidInput(
                f"expected lo <= hi, got lo = {float(lo[where])!r} > hi = {float(hi[where])!r} at index {where}"
            )
        object.__setattr__(self, "lo", _frozen(lo))
        object.__setattr__(self, "hi", _frozen(hi))

    # numpy must not try to broadcast an Interval as an object array in ``array + interval``
    __array_ufunc__ = None

    @classmethod
    def point(cls, x: ArrayLike) -> Interval:
        """The degenerate interval ``[x, x]``."""
        return cls(x, x)

    @classmethod
    def hull_of(cls, points: ArrayLike, axis: int = 0) -> Interval:
        """The smallest interval containing all ``points`` along ``axis``."""
        p = _finite_array("points", points)
        return cls(p.min(axis=axis), p.max(axis=axis))

    @property
    def shape(self) -> tuple[int, ...]:
        """Shape of the interval array."""
        return self.lo.shape

    @property
    def mid(self) -> np.ndarray:
        """Midpoints ``(lo + hi) / 2``."""
        return 0.5 * (self.lo + self.hi)

    @property
    def radius(self) -> np.ndarray:
        """Half-widths ``(hi − lo) / 2`` (>= 0)."""
        return 0.5 * (self.hi - self.lo)

    @property
    def width(self) -> np.ndarray:
        """Widths ``hi − lo`` (>= 0)."""
        return self.hi - self.lo

    def __add__(self, other: Interval | ArrayLike) -> Interval:
        if isinstance(other, Interval):
            return Interval(self.lo + other.lo, self.hi + other.hi)
        o = _finite_array("the added value", other)
        return Interval(self.lo + o, self.hi + o)

    __radd__ = __add__

    def __neg__(self) -> Interval:
        return Interval(-self.hi, -self.lo)

    def __sub__(self, other: Interval | ArrayLike) -> Interval:
        if isinstance(other, Interval):
            return self + (-other)
        return self + (-_finite_array("the subtracted value", other))

    def __rsub__(self, other: ArrayLike) -> Interval:
        return (-self) + other

    def scale(self, factor: ArrayLike) -> Interval:
        """``factor · [lo, hi]`` elementwise; a negative factor swaps the ends.

        Args:
            factor: A real number or an array broadcastable to :attr:`shape`.
        """
        s = _finite_array("factor", factor)
        a, b = s * self.lo, s * self.hi
        return Interval(np.minimum(a, b), np.maximum(a, b))

    def __mul__(self, factor: ArrayLike) -> Interval:
        return self.scale(factor)

    __rmul__ = __mul__

    def hull(self, other: Interval) -> Interval:
        """The smallest interval containing both ``self`` and ``other`` (elementwise)."""
        if not isinstance(other, Interval):
            raise InvalidInput(f"expected an Interval to take the hull with, got {type(other).__name__}")
        return Interval(np.minimum(self.lo, other.lo), np.maximum(self.hi, other.hi))

    def contains(self, x: ArrayLike, atol: float = 0.0) -> np.ndarray:
        """Elementwise ``lo − atol <= x <= hi + atol``.

        Args:
            x: Values broadcastable to :attr:`shape`.
            atol: Absolute slack (>= 0), same unit as the interval.

        Returns:
            Boolean array of the broadcast shape. For a box (``(..., 3)``), ``.all(-1)`` says
            whether a point is inside.
        """
        xx = _finite_array("x", x)
        if not atol >= 0.0:
            raise InvalidInput(f"expected atol >= 0, got {atol!r}")
        return (self.lo - atol <= xx) & (xx <= self.hi + atol)

    def __repr__(self) -> str:
        return f"Interval(lo={self.lo!r}, hi={self.hi!r})"


@dataclass(frozen=True, eq=False)
class AffineForm:
    """An affine form ``x0 + Σ_i x_i ε_i``, ``ε_i ∈ [−1, 1]``, vectorised over a batch.

    Attributes:
        center: ``x0``, shape ``batch + value`` (``value = (d,)`` or ``()``).
        deviations: The partial deviations ``x_i``, shape ``batch + value + (k,)``: column
            ``[..., i]`` belongs to noise symbol ``ε_i``, shared with every other form.
        value_ndim: 1 for a vector-valued form (last axis of ``center`` is the vector),
            0 for a scalar-valued one.

    Raises:
        InvalidInput: On non-finite entries or inconsistent shapes.
    """

    center: np.ndarray
    deviations: np.ndarray
    value_ndim: int = 1

    def __post_init__(self) -> None:
        c = _finite_array("AffineForm.center", self.center)
        dev = _finite_array("AffineForm.deviations", self.deviations)
        if self.value_ndim not in (0, 1):
            raise InvalidInput(f"expected value_ndim 0 or 1, got {self.value_ndim!r}")
        if c.ndim < self.value_ndim:
            raise InvalidInput(
                f"expected a center with at least {self.value_ndim} dimension(s) for "
                f"value_ndim={self.value_ndim}, got shape {c.shape}"
            )
        if dev.ndim < 1:
            raise InvalidInput(f"expected deviations of shape center.shape + (k,), got {dev.shape}")
        try:
            shape = np.broadcast_shapes(c.shape, dev.shape[:-1])
        except ValueError as exc:
            raise InvalidInput(
                f"expected deviations of shape center.shape + (k,) = {c.shape} + (k,), got {dev.shape}"
            ) from exc
        if self.value_ndim == 1 and dev.shape[-2:-1] != c.shape[-1:]:
            raise InvalidInput(f"expected deviations of shape center.shape + (k,) = {c.shape} + (k,), got {dev.shape}")
        object.__setattr__(self, "center", _frozen(np.broadcast_to(c, shape)))
        dev = np.broadcast_to(dev, shape + dev.shape[-1:])
        object.__setattr__(self, "deviations", _frozen(dev))

    __array_ufunc__ = None

    # -- construction -----------------------------------------------------------------------
    @classmethod
    def from_interval(cls, interval: Interval, value_ndim: int = 1) -> AffineForm:
        """The affine form of a box, one fresh noise symbol per value component.

        Args:
            interval: The box; for ``value_ndim=1`` its last axis is the vector (k = d
                symbols, symbol ``i`` along component ``i``), for ``value_ndim=0`` k = 1.
            value_ndim: 1 (vector-valued) or 0 (scalar-valued).
        """
        if not isinstance(interval, Interval):
            raise InvalidInput(f"expected an Interval, got {type(interval).__name__}")
        rad = interval.radius
        if value_ndim == 1:
            if rad.ndim < 1:
                raise InvalidInput(f"expected an interval of shape (..., d), got {rad.shape}")
            dev = rad[..., :, None] * np.eye(rad.shape[-1])
        elif value_ndim == 0:
            dev = rad[..., None]
        else:
            raise InvalidInput(f"expected value_ndim 0 or 1, got {value_ndim!r}")
        return cls(interval.mid, dev, value_ndim)

    def _like(self, center: np.ndarray, deviations: np.ndarray) -> AffineForm:
        return AffineForm(center, deviations, self.value_ndim)

    # -- shape ------------------------------------------------------------------------------
    @property
    def n_symbols(self) -> int:
        """Number of noise symbols ``k``."""
        return int(self.deviations.shape[-1])

    @property
    def batch_shape(self) -> tuple[int, ...]:
        """Leading batch shape."""
        return self.center.shape[: self.center.ndim - self.value_ndim]

    @property
    def value_shape(self) -> tuple[int, ...]:
        """``(d,)`` for a vector-valued form, ``()`` for a scalar-valued one."""
        return self.center.shape[self.center.ndim - self.value_ndim :]

    def _with_symbols(self, k: int) -> np.ndarray:
        pad = k - self.n_symbols
        if pad <= 0:
            return self.deviations
        return np.concatenate([self.deviations, np.zeros(self.deviations.shape[:-1] + (pad,))], axis=-1)

    # -- affine operations ------------------------------------------------------------------
    def __add__(self, other: AffineForm | ArrayLike) -> AffineForm:
        if isinstance(other, AffineForm):
            if other.value_ndim != self.value_ndim:
                raise InvalidInput(
                    f"expected forms of the same value_ndim, got {self.value_ndim} and {other.value_ndim}"
                )
            k = max(self.n_symbols, other.n_symbols)
            return self._like(self.center + other.center, self._with_symbols(k) + other._with_symbols(k))
        return self.translate(other)

    __radd__ = __add__

    def __neg__(self) -> AffineForm:
        return self._like(-self.center, -self.deviations)

    def __sub__(self, other: AffineForm | ArrayLike) -> AffineForm:
        if isinstance(other, AffineForm):
            return self + (-other)
        return self.translate(-_finite_array("the subtracted value", other))

    def __rsub__(self, other: ArrayLike) -> AffineForm:
        return (-self).translate(other)

    def translate(self, offset: ArrayLike) -> AffineForm:
        """``x + offset``: moves the centre, keeps the deviations.

        Args:
            offset: Broadcastable to ``batch + value`` (e.g. a 3-vector [m]).
        """
        t = _finite_array("offset", offset)
        center = self.center + t
        dev = np.broadcast_to(self.deviations, center.shape + (self.n_symbols,))
        return self._like(center, dev)

    def scale(self, factor: ArrayLike) -> AffineForm:
        """``factor · x`` with a real factor, or one factor per batch element.

        Args:
            factor: A real number or an array broadcastable to :attr:`batch_shape`.
        """
        s = _finite_array("factor", factor)
        s = s.reshape(s.shape + (1,) * self.value_ndim)
        return self._like(s * self.center, s[..., None] * self.deviations)

    def __mul__(self, factor: ArrayLike) -> AffineForm:
        return self.scale(factor)

    __rmul__ = __mul__

    def linear_map(self, matrix: ArrayLike) -> AffineForm:
        """``M x`` for a vector-valued form: exact, the noise symbols are kept.

        Args:
            matrix: ``(m, d)`` or batched ``(..., m, d)``, broadcast against the batch.

        Returns:
            A vector-valued form of dimension ``m``.
        """
        if self.value_ndim != 1:
            raise InvalidInput("expected a vector-valued form (value_ndim=1) for a linear map, got a scalar-valued one")
        M = _finite_array("matrix", matrix)
        d = self.value_shape[0]
        if M.ndim < 2 or M.shape[-1] != d:
            raise InvalidInput(f"expected a matrix of shape (..., m, {d}), got {M.shape}")
        center = np.einsum("...ij,...j->...i", M, self.center)
        dev = np.matmul(M, self.deviations)
        return self._like(center, dev)

    def rotate(self, rotation: ArrayLike) -> AffineForm:
        """``R x`` for a rotation ``R`` (``(3, 3)`` or batched), checked to be one.

        Rotation keeps the noise-symbol structure: same ``k``, each deviation vector rotated,
        its length unchanged.

        Raises:
            InvalidInput: If ``R`` is not orthonormal with ``det R = +1`` to
                :data:`ROTATION_TOLERANCE`.
        """
        if self.value_ndim != 1:
            raise InvalidInput("expected a vector-valued form (value_ndim=1) to rotate, got a scalar-valued one")
        R = _finite_array("rotation", rotation)
        d = self.value_shape[0]
        if R.ndim < 2 or R.shape[-2:] != (d, d):
            raise InvalidInput(
                f"expected a rotation of shape (..., d, d) for a vector-valued form of "
                f"dimension d, got {R.shape} for value shape {self.value_shape}"
            )
        err = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(R.shape[-1])).max()
        det = np.linalg.det(R)
        if not err <= ROTATION_TOLERANCE or not np.all(np.abs(det - 1.0) <= ROTATION_TOLERANCE):
            worst = np.ravel(det)[np.argmax(np.abs(np.ravel(det) - 1.0))]
            raise InvalidInput(
                f"expected a rotation matrix (R^T R = I, det R = +1 to {ROTATION_TOLERANCE}), "
                f"got |R^T R - I| = {err:.3g}, det R = {worst:.6g}"
            )
        return self.linear_map(R)

    def transform(self, rotation: ArrayLike, translation: ArrayLike) -> AffineForm:
        """The rigid motion ``R x + t`` (``rotate`` then ``translate``)."""
        return self.rotate(rotation).translate(translation)

    def dot(self, vector: ArrayLike) -> AffineForm:
        """The scalar-valued form ``w · x`` of a vector-valued form.

        Args:
            vector: ``w``, shape ``(d,)`` or broadcastable to ``batch + (d,)``.
        """
        if self.value_ndim != 1:
            raise InvalidInput("expected a vector-valued form for dot, got a scalar-valued one")
        w = _finite_array("vector", vector)
        if w.ndim < 1 or w.shape[-1] != self.value_shape[0]:
            raise InvalidInput(f"expected a vector of shape (..., {self.value_shape[0]}), got {w.shape}")
        center = np.einsum("...i,...i->...", w, self.center)
        dev = np.einsum("...i,...ik->...k", w, self.deviations)
        return AffineForm(center, dev, 0)

    # -- evaluation -------------------------------------------------------------------------
    def evaluate(self, eps: ArrayLike) -> np.ndarray:
        """The value at noise symbols ``eps``.

        Args:
            eps: Values of the noise symbols in ``[−1, 1]``, shape ``(..., k)`` broadcastable
                against :attr:`batch_shape` + ``(k,)``.

        Returns:
            Array ``batch + value``.

        Raises:
            InvalidInput: If ``eps`` has the wrong last dimension or leaves ``[−1, 1]``.
        """
        e = _finite_array("eps", eps)
        if e.ndim < 1 or e.shape[-1] != self.n_symbols:
            raise InvalidInput(f"expected eps of shape (..., {self.n_symbols}), got {e.shape}")
        if np.any(np.abs(e) > 1.0):
            raise InvalidInput(f"expected noise symbols in [-1, 1], got max |eps| = {float(np.abs(e).max())!r}")
        if self.value_ndim == 1:
            return self.center + np.einsum("...ik,...k->...i", self.deviations, e)
        return self.center + np.einsum("...k,...k->...", self.deviations, e)

    def radius(self) -> np.ndarray:
        """``Σ_i |x_i|`` per component: the half-width of :meth:`bounds`."""
        return np.abs(self.deviations).sum(axis=-1)

    def bounds(self) -> Interval:
        """The tightest per-component interval containing the form: ``x0 ± Σ_i |x_i|``.

        Every value at ``ε ∈ [−1, 1]^k`` lies inside, and each bound is attained at a corner
        of the noise cube.
        """
        r = self.radius()
        return Interval(self.center - r, self.center + r)

    def corners(self) -> np.ndarray:
        """The values at the ``2**k`` corners of the noise cube, in :func:`sign_patterns` order.

        Returns:
            Array ``batch + (2**k,) + value``.

        Raises:
            InvalidInput: If ``k`` exceeds :data:`MAX_CORNER_SYMBOLS`.
        """
        S = sign_patterns(self.n_symbols)
        if self.value_ndim == 1:
            return self.center[..., None, :] + np.einsum("...ik,jk->...ji", self.deviations, S)
        return self.center[..., None] + self.deviations @ S.T

    def __repr__(self) -> str:
        return f"AffineForm(batch_shape={self.batch_shape}, value_shape={self.value_shape}, n_symbols={self.n_symbols})"
