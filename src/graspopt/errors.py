"""Exceptions raised by graspopt.

Every error the library raises on purpose derives from :class:`GraspoptError`, so a caller
can catch one class. Each subclass carries the data that explains it as attributes (the
offending value, the nearest valid thing) and says it in its message; input checks raise,
they never ``assert``.

Hierarchy::

    GraspoptError
    ├── InvalidInput (also a ValueError)        wrong shape, NaN, out-of-range scalar
    ├── HandModelError                          malformed or unsupported URDF
    │   ├── FrameNotFound (also a KeyError)     a frame / link / joint name that is not there
    │   └── UnsupportedFingerStructure          a finger the closed form cannot handle
    ├── UnknownMaterial (also a KeyError)       a material name that is not registered
    ├── UnreachableTarget                       a contact target outside the workspace
    ├── OutsideJointLimits                      every solution violates a joint limit
    ├── SolverFailed                            an optimisation did not converge / is infeasible
    ├── GraspNotFound                           no grasp of the object exists for the hand / fingers
    └── MissingDependency (also an ImportError) an optional extra (e.g. ``sim``) is not installed
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

__all__ = [
    "FrameNotFound",
    "GraspNotFound",
    "GraspoptError",
    "HandModelError",
    "InvalidInput",
    "MissingDependency",
    "OutsideJointLimits",
    "SolverFailed",
    "UnknownMaterial",
    "UnreachableTarget",
    "UnsupportedFingerStructure",
]


class GraspoptError(Exception):
    """Base class of every error graspopt raises on purpose."""


class InvalidInput(GraspoptError, ValueError):
    """An argument has the wrong shape, a non-finite value or a value out of its range."""


class HandModelError(GraspoptError):
    """A URDF is malformed, or describes a hand graspopt cannot use."""


class FrameNotFound(HandModelError, KeyError):
    """A frame, link, joint or finger name that the hand does not have.

    Attributes:
        name: The name that was asked for.
        available: The names that exist, sorted.
    """

    def __init__(self, what: str, name: str, available: Iterable[str]) -> None:
        self.name = name
        self.available = sorted(available)
        shown = ", ".join(self.available[:40]) + (" ..." if len(self.available) > 40 else "")
        super().__init__(f"{what} {name!r} not found; available: {shown}")

    def __str__(self) -> str:  # KeyError would quote the message otherwise
        return str(self.args[0])


class UnsupportedFingerStructure(HandModelError):
    """A finger whose joints do not have the structure an algorithm needs.

    Attributes:
        finger: Name of the finger.
        joint: Name of the joint that breaks the structure.
        reason: What is wrong with it.
    """

    def __init__(self, finger: str, joint: str, reason: str) -> None:
        self.finger = finger
        self.joint = joint
        self.reason = reason
        super().__init__(f"finger {finger!r}: joint {joint!r} {reason}")


class UnknownMaterial(GraspoptError, KeyError):
    """A fingertip material name that is not registered.

    Attributes:
        name: The name that was asked for.
        known: The registered names, sorted.
    """

    def __init__(self, name: str, known: Iterable[str]) -> None:
        self.name = name
        self.known = sorted(known)
        super().__init__(f"unknown material {name!r}; known materials: {', '.join(self.known)}")

    def __str__(self) -> str:
        return str(self.args[0])


class UnreachableTarget(GraspoptError):
    """A contact target that no configuration of the finger reaches.

    Attributes:
        finger: Name of the finger.
        point: The target contact point in the world frame [m].
        distance: How far the target lies outside the workspace [m] (> 0).
    """

    def __init__(self, finger: str, point: Sequence[float], distance: float, detail: str = "") -> None:
        self.finger = finger
        self.point = tuple(float(x) for x in point)
        self.distance = float(distance)
        pt = ", ".join(f"{1e3 * x:.3f}" for x in self.point)
        extra = f" ({detail})" if detail else ""
        super().__init__(
            f"finger {finger!r}: target ({pt}) mm is unreachable, "
            f"{1e3 * self.distance:.3f} mm outside the workspace{extra}"
        )


class OutsideJointLimits(GraspoptError):
    """Every solution puts some joint outside its limits.

    Attributes:
        joint: Name of the joint of the nearest solution that is out of its limits.
        value: Its value [rad].
        lower: Its lower limit [rad].
        upper: Its upper limit [rad].
    """

    def __init__(self, joint: str, value: float, lower: float, upper: float, detail: str = "") -> None:
        self.joint = joint
        self.value = float(value)
        self.lower = float(lower)
        self.upper = float(upper)
        extra = f" ({detail})" if detail else ""
        super().__init__(
            f"joint {joint!r} would be at {self.value:.6f} rad, outside its limits "
            f"[{self.lower:.6f}, {self.upper:.6f}] rad (at {math.degrees(self.value):.3f} deg, outside "
            f"[{math.degrees(self.lower):.3f}, {math.degrees(self.upper):.3f}] deg){extra}"
        )


class SolverFailed(GraspoptError):
    """An optimisation ended without a feasible optimum.

    Attributes:
        status: The solver's return status.
        violated: Names of the constraints violated at the returned point.
        result: The full result object, for inspection.
    """

    def __init__(self, status: str, violated: Sequence[str] = (), result: object = None) -> None:
        self.status = status
        self.violated = tuple(violated)
        self.result = result
        which = f"; violated: {', '.join(self.violated)}" if self.violated else ""
        super().__init__(f"solver ended with status {status!r}{which}")


class GraspNotFound(GraspoptError):
    """Grasp synthesis found no grasp: the object cannot be held by these fingers.

    Attributes:
        fingers: The fingers (or pairs, joined with ``+``) that were tried.
        residual: The smallest constraint violation reached over every start [m or rad
            as named in the message]; ``inf`` when no start could be made.
        hint: What to change (object size, fingers, locked joints, margins).
    """

    def __init__(self, fingers: Sequence[str], residual: float, reason: str, hint: str) -> None:
        self.fingers = tuple(fingers)
        self.residual = float(residual)
        self.hint = hint
        super().__init__(
            f"no grasp found with {', '.join(self.fingers)}: {reason} (best residual {self.residual:.3g}); {hint}"
        )


class MissingDependency(GraspoptError, ImportError):
    """An optional dependency that a feature needs is not installed.

    Attributes:
        package: The distribution that is missing (e.g. ``"mujoco"``).
        extra: The graspopt extra that installs it (e.g. ``"sim"``).
    """

    def __init__(self, package: str, extra: str, feature: str) -> None:
        self.package = package
        self.extra = extra
        super().__init__(
            f"{feature} needs the optional package {package!r}, which is not installed: "
            f"pip install 'graspopt[{extra}]' (or pip install {package})"
        )
