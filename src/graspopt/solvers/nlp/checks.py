"""Input checks of the NLP's solves: finite numbers, 3-vectors, per-finger mappings, bounds.

Each raises :class:`~graspopt.errors.InvalidInput` naming the input and what was expected.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from ...errors import InvalidInput


def _finite(name: str, value: object, unit: str) -> float:
    if isinstance(value, bool):
        raise InvalidInput(f"{name}: expected a finite number{unit}, got {value!r}")
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError) as exc:
        raise InvalidInput(f"{name}: expected a finite number{unit}, got {value!r}") from exc
    if not math.isfinite(v):
        raise InvalidInput(f"{name}: expected a finite number{unit}, got {value!r}")
    return v


def _vector3(name: str, value: object) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInput(f"{name}: expected 3 finite values [m], got {value!r}") from exc
    if arr.shape != (3,) or not np.isfinite(arr).all():
        raise InvalidInput(f"{name}: expected 3 finite values [m], got {value!r}")
    return arr


def _per_finger(name: str, mapping: object, fingers: Sequence[str], *, required: bool) -> dict[str, object]:
    if mapping is None:
        if required:
            raise InvalidInput(f"{name}: expected a mapping finger -> value for {', '.join(fingers)}, got None")
        return {}
    if not isinstance(mapping, Mapping):
        raise InvalidInput(f"{name}: expected a mapping finger -> value, got {type(mapping).__name__}")
    unknown = [k for k in mapping if k not in fingers]
    if unknown:
        raise InvalidInput(f"{name}: unknown finger(s) {unknown}; the problem's fingers are {', '.join(fingers)}")
    if required and len(mapping) != len(fingers):
        missing = [f for f in fingers if f not in mapping]
        raise InvalidInput(f"{name}: missing finger(s) {missing}; expected one entry for each of {', '.join(fingers)}")
    return mapping  # type: ignore[return-value]


def _bounds_pair(name: str, value: object) -> tuple[float, float]:
    try:
        lo, hi = value  # type: ignore[misc]
    except (TypeError, ValueError) as exc:
        raise InvalidInput(f"{name}: expected (lower, upper) [rad], got {value!r}") from exc
    lo, hi = _finite(name, lo, " [rad]"), _finite(name, hi, " [rad]")
    if lo > hi:
        raise InvalidInput(f"{name}: expected lower <= upper [rad], got ({lo!r}, {hi!r})")
    return lo, hi
