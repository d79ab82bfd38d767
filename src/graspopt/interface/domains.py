"""The θ1 domains of a grasp, for the CLI's ``domain`` and ``grasp`` commands (any hand).

Per grasping finger: the paper's analytic domain (closed-form fingers only), with its
premises measured at the grasp (:class:`graspopt.planning.domain.AnalyticPremise`), and the
domain by continuation (any finger: its first joint plays θ1), with how each end was found.
Each domain is against one partner finger (the pair test of the paper, also in three- and
four-finger grasps). Angles [rad] relative to θ1 at the grasp; degrees only in :func:`domain_lines`.
"""

from __future__ import annotations

from collections.abc import Callable

from ..model.grasp import Grasp
from ..model.hand import Hand
from ..planning.domain import ANALYTIC_MAX_TILT, analytic_domain
from ..units import deg, mm

#: What each method assumes, printed beside its numbers.
ASSUMES = {
    "analytic": (
        "the paper's formula: the contact stays put while theta1 turns, and the pad normal and the lines lie in "
        f"the plane perpendicular to the yaw axis (applicable while both tilt <= {deg(ANALYTIC_MAX_TILT):.0f} deg)"
    ),
    "continuation": (
        "theta1 turned in 1 deg steps (ends bisected to 0.01 deg), the finger's other joints re-solved so that "
        "its contact stays on the object with beta fixed; the object and the partner finger stay still"
    ),
}


def _span(b: tuple[float, float] | None) -> list[float] | None:
    return None if b is None else [float(b[0]), float(b[1])]


def grasp_domains(
    hand: Hand,
    grasp: Grasp,
    material: object,
    fingers: tuple[str, ...] | None = None,
    *,
    continuation: bool = True,
    progress: Callable[[], None] | None = None,
) -> dict[str, dict]:
    """Finger -> ``{"partner", "analytic", "continuation"}`` (JSON-ready, SI units).

    ``analytic`` is None on a finger that is not of the paper's structure, else ``sub``,
    ``main``, ``applicable`` and the premise (``normal_tilt``, ``line_tilt`` [rad], ``lever``
    [m]). ``continuation`` (None unless asked) has ``sub``, ``main`` and ``ends`` (lower,
    upper end of the main domain: ``reason``, ``detail``).
    """
    from ..planning.continuation import continuation_domain

    out = {}
    for f in grasp.fingers if fingers is None else fingers:
        partner = next(o for o in grasp.fingers if o != f)
        entry: dict = {"partner": partner, "analytic": None, "continuation": None}
        if hand.is_paper_structured(f):
            a = analytic_domain(hand, grasp, material, f, partner)
            p = a.premise
            entry["analytic"] = {
                "sub": _span(a.sub),
                "main": _span(a.main),
                "applicable": a.applicable,
                "normal_tilt": p.normal_tilt,
                "line_tilt": p.line_tilt,
                "lever": p.lever,
            }
        if continuation:
            c = continuation_domain(hand, grasp, material, f, other=partner, progress=progress)
            entry["continuation"] = {
                "sub": _span(c.sub),
                "main": _span(c.main),
                "ends": [{"reason": b.reason, "detail": b.detail} for b in c.main_ends],
            }
        out[f] = entry
    return out


def domain_lines(domains: dict[str, dict], label: str) -> list[str]:
    """The text report of :func:`grasp_domains` (degrees, mm), with what each method assumes.

    ``label`` names the material; each line starts ``finger F, LABEL:``.
    """

    def fmt(b: list[float] | None) -> str:
        return "empty" if b is None else f"[{deg(b[0]):+.2f}, {deg(b[1]):+.2f}] deg"

    lines = []
    for f, d in domains.items():
        a, c = d["analytic"], d["continuation"]
        head = f"finger {f}, {label}:"
        if a is None:
            lines.append(f"{head} analytic n/a (not a finger of the paper's structure), against {d['partner']}")
        else:
            why = (
                f"normal tilt {deg(a['normal_tilt']):.1f} deg, line tilt {deg(a['line_tilt']):.1f} deg, "
                f"contact {mm(a['lever']):.1f} mm from the yaw axis"
            )
            if a["applicable"]:
                lines.append(
                    f"{head} analytic sub {fmt(a['sub'])}, main {fmt(a['main'])}, against {d['partner']} ({why})"
                )
            else:  # the numbers exist (--json) but describe no turning of this finger
                lines.append(f"{head} analytic n/a (its premises fail: {why}), against {d['partner']}")
        if c is not None:
            ends = " / ".join(e["reason"] for e in c["ends"])
            lines.append(f"{head} continuation sub {fmt(c['sub'])}, main {fmt(c['main'])} (main ends: {ends})")
    lines.append("(sub keeps the initial grasp equilibrium, main keeps some equilibrium; see graspopt.planning.domain)")
    for method, text in ASSUMES.items():
        lines.append(f"{method}: {text}")
    return lines
