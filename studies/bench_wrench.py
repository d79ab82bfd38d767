"""Benchmark of the n-finger equilibrium (issue 11 §4): µs per grasp, batched, beside the 16 lines.

In one process, on contact frames computed beforehand (forward kinematics not timed):

- ``sixteen_lines``: today's two-finger test, :func:`graspopt.contact.cones.pair_equilibrium`,
  on the prototype at ``--n`` seeded configurations near the paper's start (the baseline);
- ``n2`` / ``n2_gravity``: :func:`graspopt.contact.wrench.wrench_equilibrium` on the same
  frames, without a load and with the 70 mm PLA sphere's weight at the midpoint of one corner
  line (so that the line search runs on every grasp: elsewhere two point contacts cannot carry
  the weight's torque about their line and most lines are discarded at once);
- ``n3`` / ``n4`` (and ``_gravity``): generated hands with three and four fingers
  (:class:`graspopt.model.generator.HandParameters`) at ``--n-many`` seeded configurations
  within ±``--spread-many`` rad of the ring start (:func:`graspopt.planning.ring.ring_grasp`).

Each figure is the fastest of ``--repeat`` runs after one warm-up, per grasp. Goals of the
issue: n = 2 with gravity <= 20 µs, n = 4 <= 200 µs per grasp batched.

    python studies/bench_wrench.py [--n 20000] [--n-many 10] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from collections.abc import Callable

import numpy as np

import graspopt
from graspopt.contact.cones import pair_equilibrium
from graspopt.contact.fingertips import contact_frames
from graspopt.contact.wrench import gravity_wrench, object_mass, wrench_equilibrium
from graspopt.planning.ring import ring_grasp

GOAL_N2_GRAVITY_US = 20.0  # [µs per grasp] issue 11 §4
GOAL_N4_US = 200.0  # [µs per grasp] issue 11 §4


def best_time(fn: Callable[[], object], repeat: int) -> float:
    """The fastest of ``repeat`` runs of ``fn`` after one warm-up [s]."""
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def near(hand: graspopt.Hand, q0: np.ndarray, n: int, spread: float, seed: int) -> np.ndarray:
    lo, hi = np.maximum(hand.lower, q0 - spread), np.minimum(hand.upper, q0 + spread)
    return lo + (hi - lo) * np.random.default_rng(seed).random((n, hand.nq))


def run(n: int, n_many: int, repeat: int, spread: float, spread_many: float, seed: int, material: str) -> dict:
    """The figures [µs per grasp] and the fraction of grasps that hold, per case."""
    contact = graspopt.resolve_contact(material)
    mu, r = contact.friction_coefficient, contact.clearance_radius
    sphere = graspopt.Sphere()
    mass = object_mass(sphere)
    out: dict = {"n": n, "n_many": n_many, "material": material, "repeat": repeat, "seed": seed}
    hand = graspopt.load_hand("prototype")
    q = near(hand, graspopt.initial_grasp(hand, sphere).q, n, spread, seed)
    fr = contact_frames(hand, q, ("A", "B"))
    a, b = fr["A"], fr["B"]
    # the weight at the midpoint of the line joining corner 0 of A and corner 0 of B: at least
    # that line carries no torque about itself, so the 1-D search runs on every grasp
    pa, pb = a.interval_points(r)[..., 0, :], b.interval_points(r)[..., 0, :]
    load = gravity_wrench(mass, 0.5 * (pa + pb))
    cases: dict[str, Callable[[], object]] = {
        "sixteen_lines": lambda: pair_equilibrium(a, b, mu, r),
        "n2": lambda: wrench_equilibrium([a, b], mu, r),
        "n2_gravity": lambda: wrench_equilibrium([a, b], mu, r, load),
    }
    for k in (3, 4):
        h = graspopt.load_hand(graspopt.HandParameters(name=f"ring{k}", n_fingers=k))
        g = ring_grasp(h, sphere)
        qk = near(h, g.q, n_many, spread_many, seed)
        frk = contact_frames(h, qk)
        frames = [frk[f] for f in g.fingers]
        wk = gravity_wrench(mass, g.obj.com)
        cases[f"n{k}"] = lambda frames=frames: wrench_equilibrium(frames, mu, r)
        cases[f"n{k}_gravity"] = lambda frames=frames, wk=wk: wrench_equilibrium(frames, mu, r, wk)
    for name, fn in cases.items():
        size = n if name.startswith(("sixteen", "n2")) else n_many
        reps = repeat if size == n else 1  # the n >= 3 cases take seconds per batch
        out[f"us_per_grasp_{name}"] = best_time(fn, reps) / size * 1e6
        out[f"holds_fraction_{name}"] = float(np.mean(fn().holds))
    out["goal_n2_gravity_us"] = GOAL_N2_GRAVITY_US
    out["goal_n4_us"] = GOAL_N4_US
    out["meets_n2_gravity_goal"] = out["us_per_grasp_n2_gravity"] <= GOAL_N2_GRAVITY_US
    out["meets_n4_goal"] = max(out["us_per_grasp_n4"], out["us_per_grasp_n4_gravity"]) <= GOAL_N4_US
    out["python"] = platform.python_version()
    out["machine"] = f"{platform.machine()}, {os.cpu_count()} CPUs"
    return out


def lines(res: dict) -> list[str]:
    """The printed table."""
    rows = [f"n-finger equilibrium, {res['material']}: µs per grasp (batched), fraction holding"]
    labels = {
        "sixteen_lines": f"n = 2, 16-line test (baseline), batch {res['n']}",
        "n2": f"n = 2, no load, batch {res['n']}",
        "n2_gravity": f"n = 2, gravity, batch {res['n']}",
        "n3": f"n = 3, no load, batch {res['n_many']}",
        "n3_gravity": f"n = 3, gravity, batch {res['n_many']}",
        "n4": f"n = 4, no load, batch {res['n_many']}",
        "n4_gravity": f"n = 4, gravity, batch {res['n_many']}",
    }
    for key, label in labels.items():
        rows.append(f"  {label:38s} {res['us_per_grasp_' + key]:12.2f} µs   {res['holds_fraction_' + key]:6.1%} hold")
    rows.append(
        f"  goals: n = 2 gravity <= {GOAL_N2_GRAVITY_US:g} µs ({'met' if res['meets_n2_gravity_goal'] else 'NOT met'}),"
        f" n = 4 <= {GOAL_N4_US:g} µs ({'met' if res['meets_n4_goal'] else 'NOT met'})"
    )
    return rows


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=20_000, help="two-finger batch (default 2e4)")
    p.add_argument("--n-many", type=int, default=10, help="three- and four-finger batch (default 10)")
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--spread", type=float, default=0.2, help="two fingers: ± rad about the start")
    p.add_argument("--spread-many", type=float, default=0.1, help="three/four fingers: ± rad about the ring start")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--material", default="dragon-skin-30")
    p.add_argument("--json", action="store_true", help="print a JSON object on the last line")
    args = p.parse_args(argv)
    if args.n < 1 or args.n_many < 1 or args.repeat < 1:
        p.error("expected --n, --n-many and --repeat >= 1")
    res = run(args.n, args.n_many, args.repeat, args.spread, args.spread_many, args.seed, args.material)
    print("\n".join(lines(res)))
    if args.json:
        print(json.dumps(res))
    return 0


if __name__ == "__main__":
    sys.exit(main())
