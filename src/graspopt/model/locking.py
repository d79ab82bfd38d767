"""Joints fixed at given values, and mimic joints' limits: the hand's model as graspopt uses it.

``lock`` fixes named joints (a wrist, an arm, a floating base) at given values: Pinocchio's
``buildReducedModel`` folds each locked joint into the placements that follow it, so the
reduced model has no coordinate for it and every frame keeps its name. A locked leader takes
its mimic followers with it (at ``multiplier · value + offset``); a follower alone cannot be
locked (lock its leader).

Mimic joints (``<mimic>``, parsed by Pinocchio with ``mimic=True``) have no coordinate of
their own: ``q`` holds the independent joints only. Pinocchio keeps no limit for a follower,
so the leader's limits are narrowed here to the range in which every follower stays inside
its own URDF limits, ``(follower_limit − offset) / multiplier``. This is the one place where a
limit is changed; :attr:`graspopt.model.hand.Hand.lower` documents it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
import pinocchio as pin

from ..errors import FrameNotFound, HandModelError, InvalidInput
from .urdf_checks import MimicCoupling

__all__ = ["LockSpec", "lock_values", "narrow_mimic_limits", "reduce_model"]

#: Joints to lock: names (each at 0), or name -> value [rad or m].
LockSpec = Mapping[str, float] | Sequence[str]


def lock_values(lock: LockSpec) -> dict[str, float]:
    """``lock`` as joint name -> value [rad or m] (a name alone means 0).

    Raises:
        InvalidInput: not names or a mapping, or a non-finite or non-numeric value.
    """
    if isinstance(lock, str) or not isinstance(lock, (Mapping, Sequence)):
        raise InvalidInput(
            f"lock: expected joint names or a mapping joint name -> value [rad], got {type(lock).__name__} {lock!r}"
        )
    if isinstance(lock, Mapping):
        items = list(lock.items())
    else:
        items = [(name, 0.0) for name in lock]
    out = {}
    for name, value in items:
        if not isinstance(name, str):
            raise InvalidInput(f"lock: expected joint names (str), got {name!r}")
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise InvalidInput(f"lock[{name!r}]: expected a number [rad or m], got {value!r}")
        if not math.isfinite(float(value)):
            raise InvalidInput(f"lock[{name!r}]: expected a finite value [rad or m], got {value!r}")
        out[name] = float(value)
    return out


def reduce_model(model: pin.Model, lock: LockSpec | None, mimics: Mapping[str, MimicCoupling]) -> pin.Model:
    """The model with the ``lock`` joints fixed at their values.

    Args:
        model: The full model (mimic joints parsed).
        lock: Joint names (locked at 0) or name -> value [rad for revolute, m for prismatic]; a
            joint of several coordinates (a floating base) can only be locked at 0, which
            means Pinocchio's neutral configuration (the identity placement).
        mimics: The URDF's mimic couplings (follower name -> coupling).

    Raises:
        FrameNotFound: a locked name is not a joint of the model.
        InvalidInput: a value outside the joint's limits, a follower locked without its
            leader, a non-zero value for a multi-coordinate joint, or a malformed ``lock``.
    """
    if lock is None:
        return model
    values = lock_values(lock)
    if not values:
        return model
    q_ref = pin.neutral(model)
    ids = []
    joints = [model.names[j] for j in range(1, model.njoints)]
    for name, value in values.items():
        if not model.existJointName(name):
            raise FrameNotFound("lock: joint", name, joints)
        if name in mimics:
            leader = mimics[name].leader
            raise InvalidInput(
                f"lock: joint {name!r} mimics {leader!r} and has no value of its own; lock {leader!r} instead"
            )
        j = model.getJointId(name)
        jm = model.joints[j]
        if jm.nq != 1:
            if value != 0.0:
                raise InvalidInput(
                    f"lock[{name!r}] = {value}: {name!r} is a {jm.shortname()} of {jm.nq} coordinates; it can only "
                    "be locked at 0 (its neutral placement)"
                )
        else:
            lo, hi = float(model.lowerPositionLimit[jm.idx_q]), float(model.upperPositionLimit[jm.idx_q])
            if not lo <= value <= hi:
                raise InvalidInput(
                    f"lock[{name!r}] = {value:.6g} rad is outside the joint's limits [{lo:.6g}, {hi:.6g}] rad "
                    f"([{math.degrees(lo):.4g}, {math.degrees(hi):.4g}] deg)"
                )
            q_ref[jm.idx_q] = value
        ids.append(j)
        ids.extend(model.getJointId(c.follower) for c in mimics.values() if c.leader == name)
    try:
        return pin.buildReducedModel(model, sorted(set(ids)), q_ref)
    except (RuntimeError, ValueError) as exc:  # pragma: no cover - Pinocchio's own checks
        raise HandModelError(f"Pinocchio cannot lock {', '.join(values)}: {exc}") from exc


def narrow_mimic_limits(
    model: pin.Model, mimics: Mapping[str, MimicCoupling], limits: Mapping[str, tuple[float, float]], where: str
) -> None:
    """Narrow each leader's limits in ``model`` so that its followers stay inside theirs.

    Raises:
        HandModelError: no value of a leader keeps all its followers inside their limits.
    """
    for coupling in mimics.values():
        if not (model.existJointName(coupling.leader) and coupling.follower in limits):
            continue  # locked away
        jm = model.joints[model.getJointId(coupling.leader)]
        if jm.nq != 1:
            continue
        f_lo, f_hi = limits[coupling.follower]
        a = (f_lo - coupling.offset) / coupling.multiplier
        b = (f_hi - coupling.offset) / coupling.multiplier
        i = jm.idx_q
        lo = max(float(model.lowerPositionLimit[i]), min(a, b))
        hi = min(float(model.upperPositionLimit[i]), max(a, b))
        if not lo <= hi:
            raise HandModelError(
                f"{where}: no value of {coupling.leader!r} within its limits keeps its mimic joint "
                f"{coupling.follower!r} (= {coupling.multiplier:g} * {coupling.leader} + {coupling.offset:g}) "
                f"inside [{f_lo:.6g}, {f_hi:.6g}]; fix the limits or the coupling"
            )
        lower, upper = np.array(model.lowerPositionLimit), np.array(model.upperPositionLimit)
        lower[i], upper[i] = lo, hi
        model.lowerPositionLimit, model.upperPositionLimit = lower, upper
