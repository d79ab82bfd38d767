"""Argument checks shared by every public entry point (they serve all stages, like ``errors``).

Each check converts, checks type, shape and range, and returns the value; a refusal is an
:class:`~graspopt.errors.InvalidInput` whose message names the argument, the expected type or
range and what was given ("expected ..., got ..."), never numpy's or Python's generic words.
The one arithmetic helper, :func:`reduce_angle`, reduces an angle modulo 2π exactly.

Imports nothing of graspopt but :mod:`graspopt.errors` (tests/test_layering.py).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Iterable, Sequence

import numpy as np

from .errors import InvalidInput

__all__ = [
    "array",
    "describe",
    "instance",
    "integer",
    "names",
    "non_negative",
    "pair",
    "positive",
    "real",
    "reduce_angle",
    "too_large",
]


def describe(value: object) -> str:
    """A short description of a value for a message: its type and a repr cut to 60 characters."""
    text = repr(value)
    if len(text) > 60:
        text = text[:57] + "..."
    return f"{type(value).__name__} {text}"


def instance(name: str, value: object, cls: type | tuple[type, ...], expected: str) -> object:
    """``value`` if it is an instance of ``cls``; else InvalidInput naming ``expected``."""
    if not isinstance(value, cls):
        raise InvalidInput(f"{name}: expected {expected}, got {describe(value)}")
    return value


def array(name: str, value: object, expected: str) -> np.ndarray:
    """``value`` as a float array; anything numpy cannot read as numbers is refused by name.

    Strings and bytes are refused even where numpy would parse them ("1.5" is no number).
    """
    if isinstance(value, str | bytes) or value is None:
        raise InvalidInput(f"{name}: expected {expected}, got {describe(value)}")
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise InvalidInput(f"{name}: expected {expected}, got {describe(value)}") from None


def real(name: str, value: object, unit: str = "") -> float:
    """A finite real number (bool and strings refused; numpy scalars and 0-d arrays accepted)."""
    return _number(name, value, f"a finite value{_in(unit)}", lambda x: True)


def positive(name: str, value: object, unit: str = "") -> float:
    """A finite real number > 0."""
    return _number(name, value, f"a finite value > 0{_in(unit)}", lambda x: x > 0.0)


def non_negative(name: str, value: object, unit: str = "") -> float:
    """A finite real number >= 0."""
    return _number(name, value, f"a finite value >= 0{_in(unit)}", lambda x: x >= 0.0)


def _number(name: str, value: object, expected: str, ok: Callable[[float], bool]) -> float:
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise InvalidInput(f"{name}: expected {expected}, got {describe(value)}")
    x = float(value)
    if not (math.isfinite(x) and ok(x)):
        raise InvalidInput(f"{name}: expected {expected}, got {x!r}")
    return x


def integer(name: str, value: object, minimum: int, maximum: int | None = None, why: str = "") -> int:
    """An integer in ``[minimum, maximum]`` (bools and 2.5 refused; numpy integers accepted)."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Integral):
        raise InvalidInput(f"{name}: expected an integer >= {minimum}, got {describe(value)}")
    n = int(value)
    if n < minimum:
        raise InvalidInput(f"{name}: expected an integer >= {minimum}, got {n}")
    if maximum is not None and n > maximum:
        raise InvalidInput(f"{name}: expected an integer <= {maximum}{why}, got {n}")
    return n


def pair(name: str, value: object, unit: str = "") -> tuple[float, float]:
    """Two finite real numbers ``(a, b)`` (a list, tuple or array of two)."""
    if isinstance(value, str | bytes) or not isinstance(value, Iterable) or np.ndim(value) == 0:
        raise InvalidInput(f"{name}: expected two numbers (lo, hi){_in(unit)}, got {describe(value)}")
    items = list(value)
    if len(items) != 2:
        raise InvalidInput(f"{name}: expected two numbers (lo, hi){_in(unit)}, got {len(items)}: {describe(value)}")
    return real(f"{name}[0]", items[0], unit), real(f"{name}[1]", items[1], unit)


def names(name: str, value: object, expected: str = "a list of finger names") -> Sequence[object]:
    """A sequence of names: a list or tuple (a lone string is refused, not split into letters)."""
    if isinstance(value, str | bytes) or not isinstance(value, Iterable) or isinstance(value, np.ndarray):
        raise InvalidInput(f"{name}: expected {expected}, got {describe(value)}")
    return list(value)


def too_large(name: str, value_m: float, limit_m: float, what: str) -> InvalidInput:
    """The error of a length over its documented limit, suggesting millimetres were meant."""
    return InvalidInput(
        f"{name}: {value_m:g} m is larger than the {limit_m:g} m {what}; lengths are in metres — "
        f"did you mean {value_m / 1000.0:.3f} m ({value_m:g} mm)?"
    )


# 2π to 1280 bits (Machin's formula in integers): enough to reduce any double exactly.
_BITS = 1280


def _two_pi_fixed(bits: int) -> int:
    guard = bits + 16
    one = 1 << guard

    def atan_inv(x: int) -> int:  # atan(1/x) * 2^guard
        total, term, k, x2 = 0, one // x, 0, x * x
        while term:
            total += term // (2 * k + 1) if k % 2 == 0 else -(term // (2 * k + 1))
            term //= x2
            k += 1
        return total

    pi = 4 * (4 * atan_inv(5) - atan_inv(239))
    return (2 * pi) >> 16


_TWO_PI_FIXED = _two_pi_fixed(_BITS)


def reduce_angle(angle: float) -> float:
    """``angle`` minus the nearest multiple of the true 2π, in [−π, π] [rad].

    Exact for any finite double (the multiple is taken of 2π to 1280 bits, in integers), so
    that ``ω + 2π·10^20`` means ω; ``math.remainder(ω, 2 * math.pi)`` would subtract a
    multiple of the rounded 2π and miss by up to ``k · 2.4e-16`` rad. Angles already in
    [−π, π] are returned unchanged.
    """
    if -math.pi <= angle <= math.pi:
        return angle
    num, den = float(angle).as_integer_ratio()  # den is a power of two <= 2^1074
    scaled = (num << _BITS) // den  # exact: den divides 2^_BITS
    k = (scaled + (_TWO_PI_FIXED >> 1)) // _TWO_PI_FIXED
    return (scaled - k * _TWO_PI_FIXED) / (1 << _BITS)


def _in(unit: str) -> str:
    return f" [{unit}]" if unit else ""
