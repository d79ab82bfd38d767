"""Calibration: fit the model's free parameters on some of the paper's numbers, predict the rest.

The paper's Table II is a measurement: θ1 of one finger turned until the object drops, i.e.
the range keeping *some* equilibrium — the main domain. :func:`calibrate_friction` finds the
μ whose predicted main domain half-width (analytic or by continuation) equals the measured
one, by bisection on μ (the half-width grows with μ: the cones only widen).
:func:`fit_base_radius` fits the prototype's one unpublished dimension that moves the
continuation's domain — the distance of each finger's yaw axis from the hand centre.

**Fit/predict protocols** (issue 13 §1, :func:`run_protocol`): a :class:`Protocol` names the
numbers its parameters are fitted on — μ per material on Table I (the paper's formula) or on
Table II (the continuation), the base distance on a stated subset of Table II — and predicts
every other number: Table I by the formula (:func:`graspopt.planning.domain.analytic_domain`),
Table II by the continuation (:func:`graspopt.planning.continuation.continuation_domain`, the
object held: our model of "turn θ1 until it drops"), Fig. 7/9's loss angle (2λ in the
symmetric bend, model.md; the paper plots it but prints no number) and the paper's ordering
claims. :data:`PASS_CRITERION` was fixed before any fit was run and is the same for every
protocol.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from types import MappingProxyType

from .. import checks
from ..contact.materials import (
    TABLE_I_THETA1_DOMAIN_DEG,
    TABLE_II_THETA1_DOMAIN_DEG,
    Material,
    SoftContact,
    resolve_contact,
)
from ..errors import InvalidInput
from ..model.generator import PROTOTYPE, HandParameters
from ..model.grasp import Grasp, check_grasp, grasping_finger
from ..model.hand import Hand, load_hand
from ..model.objects import Sphere
from .continuation import continuation_domain
from .domain import analytic_domain
from .start import initial_grasp

__all__ = [
    "PASS_CRITERION",
    "PROTOCOLS",
    "SOFTNESS_ORDER",
    "Calibration",
    "Claim",
    "Criterion",
    "Fold",
    "Prediction",
    "Protocol",
    "ProtocolResult",
    "calibrate_friction",
    "fit_base_radius",
    "half_width",
    "run_protocol",
]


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
    check_grasp(hand, grasp)
    lo, hi = checks.pair("mu_bounds", mu_bounds)
    if not (0 < lo < hi and math.isfinite(hi)):
        raise InvalidInput(f"mu_bounds: expected 0 < lower < upper, got {mu_bounds!r}")
    target = half_width(checks.pair("measured", measured, "rad"))
    if not target > 0:
        raise InvalidInput(f"measured: expected lo < hi [rad], got {measured!r}")
    tolerance = checks.positive("tolerance", tolerance, "rad")
    base = resolve_contact(material)
    f = grasp.fingers[0] if finger is None else grasping_finger(hand, grasp, finger)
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


# =============================================================================== protocols
#: The paper's materials from hardest to softest (Shore 30A, 00-50, 00-30; sec. IV-A).
SOFTNESS_ORDER = ("dragon-skin-30", "ecoflex-00-50", "ecoflex-00-30")
#: Bracket of the base distance searched [m]: from just outside the contact (35 mm: the yaw
#: axis through the contact, where the continuation meets the formula) to 90 mm.
BASE_RADIUS_BOUNDS = (0.0355, 0.090)


@dataclass(frozen=True)
class Criterion:
    """When a protocol passes. Fixed before any fit (issue 13 §1); one for every protocol.

    Attributes:
        tolerance: Largest |predicted − measured| half-width of a held-out domain [rad].
        orderings: Every held-out ordering claim of the paper must be predicted.
        reason: Why this tolerance.
    """

    tolerance: float
    orderings: bool
    reason: str


#: 2°: three times the largest asymmetry of a Table II interval (|lo + hi| / 2 = 0.65°,
#: Ecoflex 00-50: the trial-to-trial scatter a mirror-symmetric model cannot reproduce), and
#: less than half the 4–7° by which Table II falls short of Table I — the gap the paper calls
#: "a little deviation due to mechanical errors", which a prediction must beat to mean
#: anything. Written down before the first fit was run (commit history of this file).
PASS_CRITERION = Criterion(
    tolerance=math.radians(2.0),
    orderings=True,
    reason="|error| <= 2 deg on every held-out half-width (3x Table II's largest interval asymmetry, "
    "0.65 deg; under half of the 4-7 deg Table I - Table II gap) and every held-out ordering claim predicted",
)


@dataclass(frozen=True)
class Fold:
    """One fit of a protocol: on which numbers, with what result.

    Attributes:
        base_fitted_on: Table II materials whose half-widths fixed the base distance (empty:
            the base distance was given).
        base_radius: The base distance used [m].
        mu: Material -> fitted μ.
        held_out: Table II materials predicted by this fold.
        note: Why a fit failed ("" when it did not).
    """

    base_fitted_on: tuple[str, ...]
    base_radius: float
    mu: Mapping[str, float]
    held_out: tuple[str, ...]
    note: str = ""


@dataclass(frozen=True)
class Prediction:
    """One number of the paper against the calibrated model.

    Attributes:
        quantity: ``"Table I"``, ``"Table II"`` or ``"Fig. 9"``.
        material: The fingertip material.
        role: ``"fitted"`` (the number fixed a parameter: its error is a residual) or
            ``"held-out"`` (predicted).
        measured: The paper's interval [rad], or None where the paper prints no number.
        predicted: The model's interval [rad] (Fig. 9: ``(0, loss angle)``), or None when the
            fit failed.
        base_radius: The base distance of the model that made it [m].
        fold: Index of the protocol's fold that made it.
    """

    quantity: str
    material: str
    role: str
    measured: tuple[float, float] | None
    predicted: tuple[float, float] | None
    base_radius: float
    fold: int = 0

    @property
    def error(self) -> float | None:
        """Predicted − measured half-width [rad] (None: no measurement or no prediction)."""
        if self.measured is None or self.predicted is None:
            return None
        return half_width(self.predicted) - half_width(self.measured)

    @property
    def end_errors(self) -> tuple[float, float] | None:
        """Predicted − measured lower and upper ends [rad] (None as for :attr:`error`)."""
        if self.measured is None or self.predicted is None:
            return None
        return (self.predicted[0] - self.measured[0], self.predicted[1] - self.measured[1])


@dataclass(frozen=True)
class Claim:
    """One of the paper's ordering claims, as the model predicts it.

    Attributes:
        text: The claim.
        where: Where the paper makes it.
        role: ``"held-out"``, or ``"fitted"`` when every number it compares was fitted.
        predicted: Whether the calibrated model reproduces it (None: the fit failed).
    """

    text: str
    where: str
    role: str
    predicted: bool | None


@dataclass(frozen=True)
class Protocol:
    """A fit/predict protocol.

    Attributes:
        name: Short name.
        description: What is fitted on what, and what is predicted.
        mu_from: ``"table1"`` (μ per material fitted to Table I with the paper's formula) or
            ``"table2"`` (to Table II with the continuation, at the given base distance).
        folds: Per fold, the Table II materials the base distance is fitted on (least squares
            of the continuation's half-widths); the others are predicted. Empty: one fit at
            ``base_radius``, every Table II number predicted (``mu_from="table1"``) or fitted.
        base_radius: The base distance when it is not fitted [m].
    """

    name: str
    description: str
    mu_from: str
    folds: tuple[tuple[str, ...], ...] = ()
    base_radius: float = PROTOTYPE.base_radius

    def __post_init__(self) -> None:
        if self.mu_from not in ("table1", "table2"):
            raise InvalidInput(f"mu_from: expected 'table1' or 'table2', got {self.mu_from!r}")
        if self.mu_from == "table2" and self.folds:
            raise InvalidInput("folds: with mu_from='table2' the base distance must be given, not fitted")
        for fold in self.folds:
            unknown = set(fold) - set(SOFTNESS_ORDER)
            if unknown or not fold:
                raise InvalidInput(f"folds: expected non-empty subsets of {', '.join(SOFTNESS_ORDER)}, got {fold!r}")


#: The protocols of issue 13 §1 compared by studies/calibration.py.
PROTOCOLS: tuple[Protocol, ...] = (
    Protocol(
        "status-quo",
        "mu <- Table I (formula); base distance 75 mm (our guess); predict all of Table II",
        "table1",
    ),
    Protocol(
        "table1+one-table2",
        "mu <- Table I (formula); base distance <- Table II Ecoflex 00-50 (continuation); "
        "predict Table II Dragon Skin 30 and Ecoflex 00-30",
        "table1",
        (("ecoflex-00-50",),),
    ),
    Protocol(
        "leave-one-out",
        "mu <- Table I (formula); base distance <- two Table II values (least squares); predict the third; three folds",
        "table1",
        (("ecoflex-00-50", "ecoflex-00-30"), ("dragon-skin-30", "ecoflex-00-30"), ("dragon-skin-30", "ecoflex-00-50")),
    ),
    Protocol(
        "table2-only-75mm",
        "mu <- Table II (continuation) at the 75 mm base distance; predict Table I (formula)",
        "table2",
    ),
    Protocol(
        "table2-only-on-axis",
        "mu <- Table II (continuation) with each yaw axis through its contact (35 mm: the formula's "
        "assumption); predict Table I (formula)",
        "table2",
        base_radius=0.035,
    ),
)


@dataclass(frozen=True)
class ProtocolResult:
    """The outcome of :func:`run_protocol`.

    Attributes:
        protocol: The protocol.
        criterion: The pass criterion applied.
        folds: The fits made.
        predictions: Every number of the paper, fitted or held out, per fold.
        claims: The ordering claims.
        passed: Whether every held-out number and claim meets the criterion.
        verdict: One sentence: why it passed, or which measurement the model cannot explain.
    """

    protocol: Protocol
    criterion: Criterion
    folds: tuple[Fold, ...]
    predictions: tuple[Prediction, ...]
    claims: tuple[Claim, ...]
    passed: bool
    verdict: str
    calibrated: HandParameters | None = field(default=None)

    def residuals(self) -> list[float]:
        """Errors on the fitted numbers [rad]."""
        return [p.error for p in self.predictions if p.role == "fitted" and p.error is not None]

    def held_out_errors(self) -> list[float]:
        """Errors on the held-out numbers [rad]."""
        return [p.error for p in self.predictions if p.role == "held-out" and p.error is not None]


class _Model:
    """The model at one base distance (hand, start, cached domains)."""

    def __init__(self, base_radius: float, tolerance: float) -> None:
        self.base_radius = base_radius
        self.params = PROTOTYPE.with_(base_radius=base_radius, name="calibration_variant")
        self.hand = load_hand(self.params)
        self.grasp = initial_grasp(self.hand, Sphere(diameter=0.070))
        self.tolerance = tolerance

    def table1(self, contact: SoftContact) -> tuple[float, float]:
        main = analytic_domain(self.hand, self.grasp, contact, "A").main
        return (0.0, 0.0) if main is None else main

    def table2(self, contact: SoftContact) -> tuple[float, float]:
        c = continuation_domain(self.hand, self.grasp, contact, "A", tolerance=self.tolerance, include_sub=False)
        return (0.0, 0.0) if c.main is None else c.main


def _rad(interval: tuple[float, float]) -> tuple[float, float]:
    return (math.radians(interval[0]), math.radians(interval[1]))


def fit_base_radius(
    mu: Mapping[str, float],
    materials: Sequence[str],
    *,
    targets: Mapping[str, float] | None = None,
    bounds: tuple[float, float] = BASE_RADIUS_BOUNDS,
    tolerance: float = math.radians(0.01),
    resolution: float = 1e-4,
) -> float:
    """The prototype's base distance whose continuation best meets Table II [m].

    Least squares of the continuation's main half-width against Table II's over
    ``materials``, by golden-section search on ``bounds`` (the half-width falls as the base
    moves out: the contact's sideways travel grows), to ``resolution`` [m].

    Args:
        mu: Material -> μ used for each material's contact.
        materials: Table II materials to fit on.
        targets: Material -> half-width to meet [rad] (default: Table II's).
        bounds: Bracket of the base distance [m].
        tolerance: Continuation bisection tolerance [rad].
        resolution: Stop when the bracket is this narrow [m].

    Raises:
        InvalidInput: an empty or unknown material list, or a bad bracket.
    """
    if resolution <= 0 or not math.isfinite(resolution):
        raise InvalidInput(f"resolution: expected a finite value > 0 m, got {resolution!r}")
    if not materials or set(materials) - set(TABLE_II_THETA1_DOMAIN_DEG):
        raise InvalidInput(f"materials: expected some of {', '.join(TABLE_II_THETA1_DOMAIN_DEG)}, got {materials!r}")
    lo, hi = (float(v) for v in bounds)
    if not (0 < lo < hi and math.isfinite(hi)):
        raise InvalidInput(f"bounds: expected 0 < lower < upper [m], got {bounds!r}")
    contacts = {m: replace(resolve_contact(m), friction_coefficient=mu[m]) for m in materials}
    goal = {m: half_width(_rad(TABLE_II_THETA1_DOMAIN_DEG[m])) for m in materials} if targets is None else targets

    def cost(b: float) -> float:
        model = _Model(b, tolerance)
        return sum((half_width(model.table2(contacts[m])) - goal[m]) ** 2 for m in materials)

    g = (math.sqrt(5.0) - 1.0) / 2.0
    a, d = lo, hi
    b, c = d - g * (d - a), a + g * (d - a)
    fb, fc = cost(b), cost(c)
    while d - a > resolution:
        if fb <= fc:
            d, c, fc = c, b, fb
            b = d - g * (d - a)
            fb = cost(b)
        else:
            a, b, fb = b, c, fc
            c = a + g * (d - a)
            fc = cost(c)
    return 0.5 * (a + d)


def _claims(
    t1: Mapping[str, float], t2: Mapping[str, float], mu: Mapping[str, float], fitted_t1: bool, fitted_t2: set[str]
) -> tuple[Claim, ...]:
    """The paper's ordering claims, as predicted from half-widths and μ (hardest first)."""
    ms = SOFTNESS_ORDER

    def rising(v: Mapping[str, float]) -> bool:
        return all(v[a] < v[b] for a, b in zip(ms, ms[1:], strict=False))

    return (
        Claim(
            "Table I widens with softness",
            "sec. IV-A, Table I: 'the workspace improves by increasing the softness'",
            "fitted" if fitted_t1 else "held-out",
            rising(t1),
        ),
        Claim(
            "Table II widens with softness",
            "sec. IV-B, Table II",
            "fitted" if fitted_t2 >= set(ms) else "held-out",
            rising(t2),
        ),
        Claim(
            "the experiment's θ1 domain is narrower than the simulation's (Table II < Table I)",
            "sec. V: 'the domain θ1 [is] slightly smaller than the simulation prediction'",
            "fitted" if fitted_t1 and fitted_t2 >= set(ms) else "held-out",
            all(t2[m] < t1[m] for m in ms),
        ),
        Claim(
            "softer fingertips keep the equilibrium to a larger φ (Fig. 7, Fig. 9)",
            "sec. IV-A (Fig. 7) and IV-B (Fig. 9)",
            "held-out",
            rising({m: math.atan(mu[m]) for m in ms}),
        ),
    )


def run_protocol(
    protocol: Protocol,
    *,
    criterion: Criterion = PASS_CRITERION,
    tolerance: float = math.radians(0.01),
    resolution: float = 1e-4,
    progress: Callable[[], None] | None = None,
) -> ProtocolResult:
    """Fit a protocol's parameters and predict everything else (module docstring).

    Args:
        protocol: The protocol.
        criterion: The pass criterion (fixed before the fit: :data:`PASS_CRITERION`).
        tolerance: Continuation bisection tolerance [rad].
        resolution: Resolution of the fitted base distance [m].
        progress: Called once per fold.

    Returns:
        The :class:`ProtocolResult`. A fit that fails (a measurement outside what any μ
        gives) is a result with ``passed=False`` and the reason in its fold's ``note``.
    """
    ms = SOFTNESS_ORDER
    base = {m: resolve_contact(m) for m in ms}
    folds: list[Fold] = []
    preds: list[Prediction] = []
    claims: list[Claim] = []
    notes: list[str] = []
    fold_specs = protocol.folds or ((),)
    for k, spec in enumerate(fold_specs):
        held = tuple(m for m in ms if m not in spec)
        if protocol.mu_from == "table1":
            # The materials' μ as fitted to Table I with the paper's formula (materials.py).
            mu = {m: base[m].friction_coefficient for m in ms}
            b = fit_base_radius(mu, spec, tolerance=tolerance, resolution=resolution) if spec else protocol.base_radius
            model = _Model(b, tolerance)
            note = ""
        else:
            b = protocol.base_radius
            model = _Model(b, tolerance)
            mu, note = {}, ""
            for m in ms:
                try:
                    cal = calibrate_friction(
                        model.hand, model.grasp, base[m], _rad(TABLE_II_THETA1_DOMAIN_DEG[m]), tolerance=tolerance
                    )
                except InvalidInput as exc:
                    note = f"Table II {m}: {exc}"
                    break
                mu[m] = cal.friction_coefficient
            held = ()
        fitted_t2 = set(spec) if protocol.mu_from == "table1" else set(ms)
        folds.append(Fold(tuple(spec), b, MappingProxyType(dict(mu)), held, note))
        if note:
            notes.append(note)
            for m in ms:
                for q, table in (("Table I", TABLE_I_THETA1_DOMAIN_DEG), ("Table II", TABLE_II_THETA1_DOMAIN_DEG)):
                    role = "fitted" if (q == "Table I") == (protocol.mu_from == "table1") else "held-out"
                    preds.append(Prediction(q, m, role, _rad(table[m]), None, b, k))
            zero = dict.fromkeys(ms, 0.0)
            claims = [replace(c, predicted=None) for c in _claims(zero, zero, zero, True, set())]
            if progress is not None:
                progress()
            continue
        contacts = {m: replace(base[m], friction_coefficient=mu[m]) for m in ms}
        t1 = {m: model.table1(contacts[m]) for m in ms}
        t2 = {m: model.table2(contacts[m]) for m in ms}
        for m in ms:
            r1 = "fitted" if protocol.mu_from == "table1" else "held-out"
            preds.append(Prediction("Table I", m, r1, _rad(TABLE_I_THETA1_DOMAIN_DEG[m]), t1[m], b, k))
            r2 = "fitted" if m in fitted_t2 else "held-out"
            preds.append(Prediction("Table II", m, r2, _rad(TABLE_II_THETA1_DOMAIN_DEG[m]), t2[m], b, k))
            # Fig. 9 (and Fig. 7) plot φ at the loss but print no number: predicted only.
            preds.append(Prediction("Fig. 9", m, "held-out", None, (0.0, 2.0 * math.atan(mu[m])), b, k))
        fold_claims = _claims(
            {m: half_width(t1[m]) for m in ms},
            {m: half_width(t2[m]) for m in ms},
            mu,
            protocol.mu_from == "table1",
            fitted_t2,
        )
        # A claim holds over folds only if every fold predicts it.
        claims = (
            list(fold_claims)
            if not claims
            else [
                replace(c, predicted=bool(c.predicted and n.predicted))
                for c, n in zip(claims, fold_claims, strict=True)
            ]
        )
        if progress is not None:
            progress()
    bad = [
        p
        for p in preds
        if p.role == "held-out" and p.measured is not None and (p.error is None or abs(p.error) > criterion.tolerance)
    ]
    bad_claims = [c for c in claims if c.role == "held-out" and c.predicted is not True] if criterion.orderings else []
    held_numbers = [p for p in preds if p.role == "held-out" and p.measured is not None]
    passed = not notes and not bad and not bad_claims and bool(held_numbers)
    if notes:
        verdict = "the fit fails, the model cannot explain " + "; ".join(notes)
    elif not held_numbers:
        verdict = "nothing held out: nothing tested"
    elif passed:
        worst = max(abs(p.error) for p in held_numbers)  # type: ignore[arg-type]
        verdict = (
            f"passes: every held-out half-width within {math.degrees(worst):.2f} deg "
            f"(criterion {math.degrees(criterion.tolerance):.1f} deg), every held-out ordering claim predicted"
        )
    else:
        parts = [
            f"{p.quantity} {p.material} off by {math.degrees(p.error):+.2f} deg" for p in bad if p.error is not None
        ]
        parts += [f"claim not predicted: {c.text}" for c in bad_claims]
        verdict = "fails: the model cannot explain " + "; ".join(parts)
    calibrated = None
    if protocol.folds and len(protocol.folds) == 1 and not notes:
        calibrated = PROTOTYPE.with_(base_radius=folds[0].base_radius, name="calibrated_prototype")
    return ProtocolResult(protocol, criterion, tuple(folds), tuple(preds), tuple(claims), passed, verdict, calibrated)
