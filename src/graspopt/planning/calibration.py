"""Calibrate a material's friction coefficient to a measured θ1 domain (issue 3 §1, Table II).

The paper's Table II is a measurement: θ1 of one finger turned until the object drops, i.e.
the range keeping *some* equilibrium — the main domain. :func:`calibrate_friction` finds the
μ whose predicted main domain half-width (analytic or by continuation) equals the measured
one, by bisection on μ (the half-width grows with μ: the cones only widen).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ..contact.materials import Material, SoftContact, resolve_contact
from ..errors import InvalidInput
from ..model.grasp import Grasp
from ..model.hand import Hand
from .continuation import continuation_domain
from .domain import analytic_domain

__all__ = ["Calibration", "calibrate_friction", "half_width"]


def half_width(domain: tuple[float, float] | None) -> float:
    """Mean half-width of a domain ``(lo, hi)`` [rad]: ``(hi − lo) / 2`` (0 if empty)."""
    return 0.0 if domain is None else 0.5 * (domain[1] - domain[0])


@dataclass(frozen=True)
class Calibration:
    """The outcome of :func:`calibrate_friction`.

    Attributes:
        contact: The contact with the calibrated μ (same clearance radius).
        friction_coefficient: The calibrated μ.
        target_half_width: The measured half-width matched [rad].
        predicted_half_width: The predicted half-width at the calibrated μ [rad].
        method: ``"analytic"`` or ``"continuation"``.
        evaluations: Domain evaluations spent.
    """

    contact: SoftContact
    friction_coefficient: float
    target_half_width: float
    predicted_half_width: float
    method: str
    evaluations: int


def calibrate_friction(
    hand: Hand,
    grasp: Grasp,
    material: str | Material | SoftContact,
    measured: tuple[float, float],
    *,
    finger: str | None = None,
    method: str = "continuation",
    mu_bounds: tuple[float, float] = (0.05, 3.0),
    tolerance: float = math.radians(0.01),
) -> Calibration:
    """Fit μ so that the predicted main θ1 domain matches a measured one.

    Args:
        hand: The hand.
        grasp: The initial grasp the domain was measured from.
        material: The material (its clearance radius is kept; only μ changes).
        measured: The measured domain ``(lo, hi)`` [rad], e.g. Table II in radians; its mean
            half-width is matched.
        finger: The finger whose θ1 turned (default: the grasp's first).
        method: ``"analytic"`` (the paper's formula) or ``"continuation"``.
        mu_bounds: The μ bracket searched.
        tolerance: Stop when the half-width matches to this [rad].

    Raises:
        InvalidInput: a bad method or bracket, or a measurement outside what the bracket gives
            (the message gives the reachable range).
    """
    if method not in ("analytic", "continuation"):
        raise InvalidInput(f"method: expected 'analytic' or 'continuation', got {method!r}")
    lo, hi = (float(v) for v in mu_bounds)
    if not (0 < lo < hi and math.isfinite(hi)):
        raise InvalidInput(f"mu_bounds: expected 0 < lower < upper, got {mu_bounds!r}")
    target = half_width(measured)
    if not target > 0:
        raise InvalidInput(f"measured: expected lo < hi [rad], got {measured!r}")
    base = resolve_contact(material)
    f = finger or grasp.fingers[0]
    count = 0

    def predict(mu: float) -> float:
        nonlocal count
        count += 1
        c = replace(base, friction_coefficient=mu)
        if method == "analytic":
            return half_width(analytic_domain(hand, grasp, c, f).main)
        return half_width(continuation_domain(hand, grasp, c, f, include_sub=False).main)

    w_lo, w_hi = predict(lo), predict(hi)
    if not w_lo <= target <= w_hi:
        raise InvalidInput(
            f"measured half-width {math.degrees(target):.3f} deg is outside what mu in [{lo}, {hi}] predicts "
            f"([{math.degrees(w_lo):.3f}, {math.degrees(w_hi):.3f}] deg, {method})"
        )
    w = w_lo
    while hi - lo > 1e-9:
        mid = 0.5 * (lo + hi)
        w = predict(mid)
        if abs(w - target) <= tolerance:
            lo = hi = mid
            break
        lo, hi = (mid, hi) if w < target else (lo, mid)
    mu = 0.5 * (lo + hi)
    contact = replace(base, friction_coefficient=mu)
    return Calibration(contact, mu, target, w, method, count)
