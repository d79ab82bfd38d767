"""Benchmark: three- and four-finger grasp synthesis, seconds per grasp (issue 10 §2's ≤ 2 s goal).

Per case, ``graspopt.synthesize_grasp`` twice in one process: cold (the first call builds the
CasADi NLP of that finger set) and warm (the NLP cached). Each figure is the wall time and the
process CPU time (``time.process_time``: on a shared machine the CPU time is the steadier one),
beside the same-process baseline: the two-finger synthesis of the Allegro's index and thumb on
the same sphere (the path issue 10's pairs take), cold and warm.

    python studies/bench_synthesis_sets.py [--json] [--cases NAME ...]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

import graspopt as go
from graspopt.model.generator import HandParameters

MATERIAL = "ecoflex-00-30"
SPHERE = go.Sphere(diameter=0.060)

#: name -> (hand source, fingers, synthesize_grasp keywords)
CASES = {
    "allegro-tripod": ("allegro-right", ("index", "middle", "thumb"), {}),
    "allegro-four": ("allegro-right", ("index", "middle", "ring", "thumb"), {}),
    "allegro-tripod-gravity": ("allegro-right", ("index", "middle", "thumb"), {"wrench": "gravity"}),
    "thumb-three-four": (HandParameters(name="thumb_three", n_fingers=4, thumb=True), ("A", "B", "C", "D"), {}),
    "thumb-three-tripod": (HandParameters(name="thumb_three", n_fingers=4, thumb=True), ("A", "B", "C"), {}),
}


def timed(hand: go.Hand, fingers: tuple[str, ...], keywords: dict) -> dict:
    """One synthesis: wall and CPU seconds, and what it found."""
    w0, c0 = time.perf_counter(), time.process_time()
    g = go.synthesize_grasp(hand, SPHERE, MATERIAL, fingers=fingers, **keywords)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    load = {"wrench": "gravity", "obj": g.obj} if keywords.get("wrench") else {}
    eq = go.equilibrium(hand, g.q, MATERIAL, fingers=g.fingers, **load)
    return {
        "wall_s": wall,
        "cpu_s": cpu,
        "margin_deg": math.degrees(g.synthesis.margin),
        "room_mm": 1e3 * g.synthesis.room,
        "confirmed": bool(eq.holds and eq.margin >= g.synthesis.margin - 1e-12),
    }


def run(names: list[str]) -> dict:
    """Cold and warm timings per case, and the two-finger baseline, in this process."""
    hands: dict = {}

    def hand_of(source: object) -> go.Hand:
        key = source if isinstance(source, str) else source.name
        if key not in hands:
            hands[key] = go.load_hand(source)
        return hands[key]

    allegro = hand_of("allegro-right")
    baseline = {k: timed(allegro, ("index", "thumb"), {}) for k in ("cold", "warm")}
    rows = {}
    for name in names:
        source, fingers, keywords = CASES[name]
        hand = hand_of(source)
        rows[name] = {k: timed(hand, fingers, keywords) for k in ("cold", "warm")}
    return {"material": MATERIAL, "object": SPHERE.label, "baseline_pair": baseline, "cases": rows, "goal_s": 2.0}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    args = parser.parse_args(argv)
    out = run(args.cases)
    if args.json:
        print(json.dumps(out))
        return 0
    b = out["baseline_pair"]
    print(f"{out['object']}, {out['material']}: seconds per grasp, wall / CPU (goal <= {out['goal_s']:g} s)")
    print(
        f"  baseline, Allegro index+thumb pair:  cold {b['cold']['wall_s']:.2f} / {b['cold']['cpu_s']:.2f}"
        f"   warm {b['warm']['wall_s']:.2f} / {b['warm']['cpu_s']:.2f}"
    )
    for name, r in out["cases"].items():
        c, w = r["cold"], r["warm"]
        print(
            f"  {name:24s} cold {c['wall_s']:.2f} / {c['cpu_s']:.2f}   warm {w['wall_s']:.2f} / {w['cpu_s']:.2f}"
            f"   margin {w['margin_deg']:.2f} deg, room {w['room_mm']:g} mm, confirmed {w['confirmed']}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
