"""What the ``graspopt`` subcommands share: argument types, common options and their checks.

Every value is checked here in the units the user typed (millimetres, degrees, MPa), before it
is converted to SI and handed to the library, so that an error names the flag and the unit on
the command line (``--translate: expected a finite length in mm, got 'nan'``) and not the
library's argument in metres. A value no hand could use (a length over
:data:`MAX_LENGTH_MM`, an angle over :data:`MAX_ANGLE_DEG`) is refused here too, so that no
overflow reaches numpy.

The one parser class, :class:`Parser`, prints usage errors as one line
``graspopt: error: ...`` (exit status 2), like every other error of the command line.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from typing import NoReturn

import numpy as np

from ..errors import InvalidInput
from ..units import from_deg, from_mm

__all__ = [
    "MAX_ANGLE_DEG",
    "MAX_LENGTH_MM",
    "MAX_TRANSLATION_MM",
    "Parser",
    "add_start_args",
    "angle_deg",
    "custom_material",
    "length_mm",
    "material_arg",
    "rotation_deg",
    "start_q",
]

#: Largest length the command line takes [mm]: 10 m, far beyond any hand's reach. Larger
#: values are refused before they are converted, so no overflow reaches the library.
MAX_LENGTH_MM = 10_000.0
#: Largest angle the command line takes [deg]: ten full turns.
MAX_ANGLE_DEG = 3600.0
#: Largest ``--translate`` [mm]: 1 m; a hand moves what it holds by millimetres (the paper's
#: tasks: 10-20 mm), so more is a slip of units, refused here in the unit typed.
MAX_TRANSLATION_MM = 1000.0

_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}


class Parser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose usage errors are one line ``graspopt: error: ...``, exit 2."""

    def error(self, message: str) -> NoReturn:
        """Print ``graspopt: error: <message> (see <prog> --help)`` on stderr and exit 2."""
        sys.stderr.write(f"graspopt: error: {message} (see {self.prog} --help)\n")
        sys.exit(2)


def _number(flag: str, text: object, unit: str, limit: float) -> float:
    try:
        value = float(text)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InvalidInput(f"{flag}: expected a number in {unit}, got {text!r}") from None
    if not math.isfinite(value):
        raise InvalidInput(f"{flag}: expected a finite number in {unit}, got {text!r}")
    if abs(value) > limit:
        raise InvalidInput(f"{flag}: expected at most {limit:g} {unit} in magnitude, got {value:g} {unit}")
    return value


def length_mm(flag: str, values: Sequence[object], limit: float = MAX_LENGTH_MM) -> np.ndarray:
    """Lengths typed in millimetres, checked (finite, |x| <= ``limit`` [mm]) -> metres."""
    return from_mm(np.array([_number(flag, v, "mm", limit) for v in values], dtype=float))


def angle_deg(flag: str, values: Sequence[object]) -> np.ndarray:
    """Angles typed in degrees, checked (finite, |x| <= MAX_ANGLE_DEG) -> radians."""
    return from_deg(np.array([_number(flag, v, "deg", MAX_ANGLE_DEG) for v in values], dtype=float))


def positive_mm(flag: str, text: object) -> float:
    """One length in millimetres that must be > 0 -> metres."""
    value = _number(flag, text, "mm", MAX_LENGTH_MM)
    if value <= 0.0:
        raise InvalidInput(f"{flag}: expected a length > 0 mm, got {value:g} mm")
    return float(from_mm(value))


def rotation_deg(pairs: Sequence[Sequence[str]] | None) -> np.ndarray:
    """``--rotate AXIS DEG`` pairs (repeatable) -> one rotation vector [rad], summed."""
    rot = np.zeros(3)
    for axis, angle in pairs or ():
        if axis not in _AXES:
            raise InvalidInput(f"--rotate: expected an axis x, y or z, got {axis!r}")
        rot = rot + np.asarray(_AXES[axis]) * angle_deg(f"--rotate {axis}", [angle])[0]
    return rot


# ---------------------------------------------------------------------------------- the start
def add_start_args(p: argparse.ArgumentParser, *, com: bool = True) -> None:
    """``--q DEG ...`` and ``--com X Y Z`` [mm]: the user's grasp instead of the paper's start."""
    p.add_argument(
        "--q",
        nargs="+",
        metavar="DEG",
        help="hand configuration [deg], in the order of `graspopt hand` (default: the paper's start, else a "
        "synthesised grasp)",
    )
    if com:
        p.add_argument(
            "--com",
            nargs=3,
            metavar=("X", "Y", "Z"),
            help="where the object's centre of mass is with --q [mm] (required with --q)",
        )


def start_q(args: argparse.Namespace, *, com_needed: bool = True) -> tuple[np.ndarray | None, np.ndarray | None]:
    """``(q [rad], com [m])`` from ``--q`` / ``--com``, or ``(None, None)`` for the paper's start.

    Raises:
        InvalidInput: ``--com`` without ``--q`` (it would be ignored), ``--q`` without
            ``--com`` where the object's position is needed, or a value that is not a
            finite number.
    """
    q_text, com_text = args.q, getattr(args, "com", None)
    if q_text is None:
        if com_text is not None:
            raise InvalidInput("--com needs --q DEG ...: the object's position is only used with a given configuration")
        return None, None
    q = angle_deg("--q", q_text)
    if com_text is None:
        if com_needed:
            raise InvalidInput("--q needs --com X Y Z [mm]: where the object's centre of mass is")
        return q, None
    return q, length_mm("--com", com_text)


# ---------------------------------------------------------------------------------- materials
_MATERIAL_KEYS = {
    "e": "E [MPa]",
    "nu": "Poisson ratio",
    "mu": "friction coefficient",
    "r": "clearance radius [mm]",
    "name": "name",
}


def custom_material(text: str):  # noqa: ANN201 - a Material, imported lazily
    """A material typed on the command line: ``E=MPA,mu=MU[,nu=NU]`` or ``r=MM,mu=MU``.

    ``E`` is Young's modulus [MPa] (r then comes from the Hertz model at the default fingertip
    radius and grip force, like the built-in silicones), ``r`` a fixed clearance radius [mm],
    ``nu`` the Poisson ratio (default 0.5) and ``mu`` the friction coefficient; ``name=NAME``
    names it (default ``custom``).

    Raises:
        InvalidInput: a key that is not one of E, nu, mu, r, name; a value that is not a
            number; or a material the library refuses (the message says which value).
    """
    from ..contact.materials import Material

    fields: dict[str, str] = {}
    for part in text.split(","):
        key, eq, value = part.partition("=")
        key = key.strip().lower()
        if not eq or key not in _MATERIAL_KEYS:
            raise InvalidInput(
                f"--material: expected a material name or KEY=VALUE pairs E=MPA,mu=MU[,nu=NU] or r=MM,mu=MU, "
                f"got {part.strip()!r} in {text!r}"
            )
        if key in fields:
            raise InvalidInput(f"--material: {key} given twice in {text!r}")
        fields[key] = value.strip()
    if "mu" not in fields or ("e" not in fields and "r" not in fields):
        raise InvalidInput(f"--material: expected mu=MU with E=MPA or r=MM, got {text!r}")

    def num(key: str, unit: str, limit: float = 1e9) -> float:
        return _number(f"--material {key}", fields[key], unit, limit)

    mu = num("mu", "(no unit)")
    kwargs: dict[str, object] = {"friction_coefficient": mu}
    if mu <= 0.0:
        raise InvalidInput(f"--material mu: expected a friction coefficient > 0, got {mu:g}")
    if "e" in fields:
        youngs = num("e", "MPa")
        if youngs <= 0.0:
            raise InvalidInput(f"--material E: expected Young's modulus > 0 MPa, got {youngs:g} MPa")
        kwargs["youngs_modulus"] = youngs * 1e6  # MPa -> Pa
    if "r" in fields:
        r = num("r", "mm", MAX_LENGTH_MM)
        if r < 0.0:
            raise InvalidInput(f"--material r: expected a clearance radius >= 0 mm, got {r:g} mm")
        kwargs["clearance_radius"] = float(from_mm(r))
    if "nu" in fields:
        nu = num("nu", "(no unit)")
        if not -1.0 < nu <= 0.5:
            raise InvalidInput(f"--material nu: expected a Poisson ratio -1 < nu <= 0.5, got {nu:g}")
        kwargs["poisson_ratio"] = nu
    return Material(
        name=fields.get("name", "custom"),
        display_name=f"custom ({text})",
        sources={k: "given on the command line" for k in kwargs},
        **kwargs,  # type: ignore[arg-type]
    )


def material_arg(value: str | list[str]):  # noqa: ANN201 - a name (str) or a Material, or a list of them
    """``--material``: a registered name as is, or a custom material (``KEY=VALUE,...``); lists item-wise.

    The command line converts ``args.material`` once, before the command runs, so every
    subcommand takes custom materials where it takes a name.
    """
    if isinstance(value, list):
        return [material_arg(v) for v in value]
    return custom_material(value) if "=" in value else value


def material_label(material: object) -> str:
    """How a ``--material`` value is shown in tables: its name."""
    return material if isinstance(material, str) else str(getattr(material, "name", material))
