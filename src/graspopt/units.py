"""The one place where millimetres and degrees meet the library's SI units.

The library works in metres, radians and newtons. Degrees and millimetres appear only at the
edges — command-line flags, study tables, plots — and are converted here; :func:`table` lays
out the plain-text tables they are printed in (the CLI, the studies and the simulator share it).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = ["deg", "from_deg", "from_mm", "mm", "table"]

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


def table(headers: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    """A plain-text table with aligned columns (markdown-compatible)."""
    cells = [[str(h) for h in headers]] + [[_fmt(c) for c in row] for row in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(headers))]
    line = lambda r: "| " + " | ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)) + " |"  # noqa: E731
    sep = "|" + "|".join("-" * (w + 2) for w in widths) + "|"
    return "\n".join([line(cells[0]), sep] + [line(r) for r in cells[1:]])


def _fmt(c: object) -> str:
    if isinstance(c, float):
        return f"{c:.4g}" if abs(c) < 1e4 else f"{c:.3e}"
    return str(c)
