"""θ1 domains on any hand: the paper's formula against the continuation at synthesised grasps.

For each hand, the grasp (the paper's start on the prototype, else
:func:`graspopt.synthesize_grasp`, seed 0) and, per grasping finger, the analytic domain
(closed-form fingers: :func:`graspopt.planning.domain.analytic_domain`, with its premises:
normal and line tilt out of the plane perpendicular to the yaw axis, the contact's distance
from that axis) and the continuation domain
(:func:`graspopt.planning.continuation.continuation_domain`, with how its main domain ends).
Degrees in the table, radians in --json.

    python studies/domains_any_hand.py [--json] [--quick] [--hands NAME ...]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

import graspopt as go
from graspopt.interface.domains import grasp_domains
from graspopt.model.generator import HandParameters
from graspopt.units import table

MATERIAL = "ecoflex-00-30"

#: name -> (load_hand source, keywords, object, paper's start?)
HANDS = {
    "prototype": ("prototype", {}, go.Sphere(diameter=0.070), True),
    "prototype-synth": ("prototype", {}, go.Sphere(diameter=0.070), False),
    "generated-3": (HandParameters(name="three", n_fingers=3), {}, go.Sphere(diameter=0.060), False),
    "gen-thumb": (HandParameters(name="thumb", n_fingers=3, thumb=True), {}, go.Sphere(diameter=0.060), False),
    "allegro-right": ("allegro-right", {}, go.Sphere(diameter=0.060), False),
    "allegro-left": ("allegro-left", {}, go.Sphere(diameter=0.060), False),
}
QUICK = ["prototype", "prototype-synth"]


def run(names: list[str]) -> dict:
    """The rows (one per hand and grasping finger) of the named hands."""
    rows = []
    for name in names:
        source, keywords, obj, start = HANDS[name]
        hand = go.load_hand(source, **keywords)
        t0 = time.perf_counter()
        if start:
            grasp = go.initial_grasp(hand, obj)
        else:
            grasp = go.synthesize_grasp(hand, obj, MATERIAL, seed=0)
        t1 = time.perf_counter()
        domains = grasp_domains(grasp.hand, grasp, MATERIAL)  # a placed hand for cube grasps on tip spheres
        t2 = time.perf_counter()
        for f, d in domains.items():
            a, c = d["analytic"], d["continuation"]
            rows.append(
                {
                    "hand": name,
                    "grasp": "paper's start" if start else "synthesised (seed 0)",
                    "finger": f,
                    "partner": d["partner"],
                    "analytic": a,
                    "continuation": c,
                    "grasp_seconds": t1 - t0,
                    "domain_seconds": (t2 - t1) / len(domains),
                }
            )
    return {"material": MATERIAL, "rows": rows}


def _span(b: list[float] | None) -> str:
    return "empty" if b is None else f"[{math.degrees(b[0]):+.2f}, {math.degrees(b[1]):+.2f}]"


def markdown(result: dict) -> str:
    """The table of a run (degrees, mm)."""
    head = ["hand", "finger", "normal / line tilt [deg]", "lever [mm]", "analytic main", "continuation main", "ends"]
    body = []
    for r in result["rows"]:
        a, c = r["analytic"], r["continuation"]
        if a is None:
            tilt, lever, am = "-", "-", "n/a (not closed-form)"
        else:
            tilt = f"{math.degrees(a['normal_tilt']):.1f} / {math.degrees(a['line_tilt']):.1f}"
            lever = f"{1e3 * a['lever']:.1f}"
            am = _span(a["main"]) + ("" if a["applicable"] else " (premises fail)")
        ends = " / ".join(e["reason"] for e in c["ends"])
        body.append([r["hand"], f"{r['finger']} vs {r['partner']}", tilt, lever, am, _span(c["main"]), ends])
    return table(head, body)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print the rows as JSON (radians, metres, seconds)")
    ap.add_argument("--quick", action="store_true", help=f"only {', '.join(QUICK)} (the smoke test)")
    ap.add_argument("--hands", nargs="+", choices=list(HANDS), default=None, help="hands (default: all)")
    args = ap.parse_args(argv)
    names = args.hands or (QUICK if args.quick else list(HANDS))
    result = run(names)
    if args.json:
        print(json.dumps(result, indent=1))
    else:
        print(f"θ1 domains [deg], {MATERIAL}; main keeps some equilibrium")
        print(markdown(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
