"""The one place where millimetres and degrees meet the library's SI units.

The library works in metres, radians and newtons. Degrees and millimetres appear only at the
edges — command-line flags, study tables, plots — and are converted here.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["deg", "from_deg", "from_mm", "mm"]

_MM_PER_M = 1000.0


def from_mm(value):  # noqa: ANN001, ANN201
    """Millimetres -> metres (floats or arrays)."""
    return np.asarray(value, dtype=float) / _MM_PER_M if not isinstance(value, float | int) else value / _MM_PER_M


def mm(value):  # noqa: ANN001, ANN201
    """Metres -> millimetres (floats or arrays)."""
    return np.asarray(value, dtype=float) * _MM_PER_M if not isinstance(value, float | int) else value * _MM_PER_M


def from_deg(value):  # noqa: ANN001, ANN201
    """Degrees -> radians (floats or arrays)."""
    return np.radians(value) if not isinstance(value, float | int) else math.radians(value)


def deg(value):  # noqa: ANN001, ANN201
    """Radians -> degrees (floats or arrays)."""
    return np.degrees(value) if not isinstance(value, float | int) else math.degrees(value)
