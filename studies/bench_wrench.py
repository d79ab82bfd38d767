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
  within ±``--spread-many`` rad of the ring start (:func:`graspopt.planning.ring.ring_grasp`),
  with the default LP engine (the batched numpy simplex); ``..._highs``: the first
  ``--n-reference`` of them with ``backend="highs"`` (HiGHS through CasADi, the reference
  engine: the same LPs and search), so the ratio holds on a noisy machine;
  ``lps_per_grasp_...`` / ``pivots_per_grasp_...``: the LPs asked and the compiled simplex's
  pivots per grasp (deterministic);
- ``plan3_step``: one step of a three-finger plan (the generated hand, a 5 mm lift with a 0.1 rad
  turn, ecoflex-00-30), every step checked with the n-finger model: the time of a plan of 2k
  steps minus that of k steps, over k, median of three (ms per step).

Each figure is the fastest of ``--repeat`` runs after one warm-up, per grasp (the HiGHS rows:
one run). ``first_call_cold_s`` / ``first_call_s``: a fresh interpreter's first n = 3 call less
its second, with an empty numba cache of its own (the search's compilation) and with the
package's cache (its load). Goals of the issue: n = 2 with gravity <= 20 µs, n = 4 <= 200 µs per
grasp batched.

    python studies/bench_wrench.py [--n 20000] [--n-many 200] [--n-reference 10] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable

import numpy as np

import graspopt
from graspopt.contact import wrench
from graspopt.contact.cones import pair_equilibrium
from graspopt.contact.fingertips import contact_frames
from graspopt.contact.wrench import gravity_wrench, object_mass, wrench_equilibrium
from graspopt.model.objects import Displacement
from graspopt.planning.planner import plan
from graspopt.planning.ring import ring_grasp

GOAL_N2_GRAVITY_US = 20.0  # [µs per grasp] issue 11 §4
GOAL_N4_US = 200.0  # [µs per grasp] issue 11 §4


def best_time(fn: Callable[[], object], repeat: int, warm_up: bool = True) -> float:
    """The fastest of ``repeat`` runs of ``fn`` after one warm-up [s]."""
    if warm_up:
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


def lps_asked(fn: Callable[[], object]) -> tuple[int, int, object]:
    """The LPs ``fn`` asks and the simplex's pivots (counted by
    :func:`graspopt.contact.wrench_many.search_many`), its result."""
    count = [0, 0]
    search = wrench.search_many

    def counting(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202
        lps, pivots = np.zeros(len(args[0]), dtype=np.int64), np.zeros(len(args[0]), dtype=np.int64)
        out = search(*args, **kwargs, lp_counts=lps, pivot_counts=pivots)
        count[0] += int(lps.sum())
        count[1] += int(pivots.sum())
        return out

    wrench.search_many = counting
    try:
        res = fn()
    finally:
        wrench.search_many = search
    return count[0], count[1], res


_FIRST_CALL = """
import time, numpy as np, graspopt
from graspopt.contact.fingertips import contact_frames
from graspopt.contact.wrench import wrench_equilibrium
from graspopt.planning.ring import ring_grasp
hand = graspopt.load_hand(graspopt.HandParameters(name="ring3", n_fingers=3))
g = ring_grasp(hand, graspopt.Sphere())
fr = contact_frames(hand, np.tile(g.q, (2, 1)))
frames = [fr[f] for f in g.fingers]
times = []
for _ in range(2):
    t0 = time.perf_counter()
    wrench_equilibrium(frames, 0.5, 0.002)
    times.append(time.perf_counter() - t0)
print(times[0] - times[1])
"""


def first_call_s(cold: bool) -> float:
    """A fresh interpreter's first n = 3 call less its second [s]: numba's import and the search's
    compilation (``cold``: into an empty ``NUMBA_CACHE_DIR`` of the child only) or cache load."""
    env = dict(os.environ)
    with tempfile.TemporaryDirectory() as cache:
        if cold:
            env["NUMBA_CACHE_DIR"] = cache
        done = subprocess.run([sys.executable, "-c", _FIRST_CALL], capture_output=True, text=True, env=env, check=True)
    return float(done.stdout.strip().splitlines()[-1])


def plan_step_ms(k: int) -> float:
    """ms per step of a three-finger plan: (plan of 2k steps − plan of k steps) / k, median of 3."""
    hand = graspopt.load_hand(graspopt.HandParameters(name="ring3", n_fingers=3))
    grasp = ring_grasp(hand, graspopt.Sphere())
    motion = Displacement(translation=(0.0, 0.0, 0.005), rotation_vector=(0.0, 0.0, 0.1))
    plan(hand, grasp, motion, "ecoflex-00-30", steps=k)
    per = []
    for _ in range(3):
        t = {}
        for steps in (2 * k, k):
            t0 = time.perf_counter()
            plan(hand, grasp, motion, "ecoflex-00-30", steps=steps)
            t[steps] = time.perf_counter() - t0
        per.append((t[2 * k] - t[k]) / k)
    return sorted(per)[1] * 1e3


def run(
    n: int,
    n_many: int,
    n_ref: int,
    repeat: int,
    spread: float,
    spread_many: float,
    seed: int,
    material: str,
    plan_steps: int = 4,
) -> dict:
    """The figures [µs per grasp] and the fraction of grasps that hold, per case."""
    contact = graspopt.resolve_contact(material)
    mu, r = contact.friction_coefficient, contact.clearance_radius
    sphere = graspopt.Sphere()
    mass = object_mass(sphere)
    out: dict = {"n": n, "n_many": n_many, "n_reference": n_ref, "material": material, "repeat": repeat, "seed": seed}
    hand = graspopt.load_hand("prototype")
    q = near(hand, graspopt.initial_grasp(hand, sphere).q, n, spread, seed)
    fr = contact_frames(hand, q, ("A", "B"))
    a, b = fr["A"], fr["B"]
    # the weight at the midpoint of the line joining corner 0 of A and corner 0 of B: at least
    # that line carries no torque about itself, so the 1-D search runs on every grasp
    pa, pb = a.interval_points(r)[..., 0, :], b.interval_points(r)[..., 0, :]
    load = gravity_wrench(mass, 0.5 * (pa + pb))
    cases: dict[str, tuple[int, Callable[[], object]]] = {
        "sixteen_lines": (n, lambda: pair_equilibrium(a, b, mu, r)),
        "n2": (n, lambda: wrench_equilibrium([a, b], mu, r)),
        "n2_gravity": (n, lambda: wrench_equilibrium([a, b], mu, r, load)),
    }
    agree = {}
    for k in (3, 4):
        h = graspopt.load_hand(graspopt.HandParameters(name=f"ring{k}", n_fingers=k))
        g = ring_grasp(h, sphere)
        qk = near(h, g.q, n_many, spread_many, seed)
        frk = contact_frames(h, qk)
        frames = [frk[f] for f in g.fingers]
        frk_few = contact_frames(h, qk[:n_ref])
        few = [frk_few[f] for f in g.fingers]
        wk = gravity_wrench(mass, g.obj.com)
        for name, w in ((f"n{k}", None), (f"n{k}_gravity", wk)):
            cases[name] = (n_many, lambda frames=frames, w=w: wrench_equilibrium(frames, mu, r, w))
            cases[name + "_highs"] = (n_ref, lambda few=few, w=w: wrench_equilibrium(few, mu, r, w, backend="highs"))
            agree[name] = (few, w)
    for name, (size, fn) in cases.items():
        if name[1] in "34":  # the warm-up counts the LPs and pivots, then the fastest of the runs
            lps, pivots, res = lps_asked(fn)
            runs = 1 if name.endswith("highs") else repeat
            out[f"us_per_grasp_{name}"] = best_time(fn, runs, warm_up=False) / size * 1e6
            out[f"lps_per_grasp_{name}"] = lps / size
            if not name.endswith("highs"):
                out[f"pivots_per_grasp_{name}"] = pivots / size
        else:
            out[f"us_per_grasp_{name}"] = best_time(fn, repeat) / size * 1e6
            res = fn()
        out[f"holds_fraction_{name}"] = float(np.mean(res.holds))
    for name, (few, w) in agree.items():  # the two engines on the same grasps
        d = wrench_equilibrium(few, mu, r, w).margin - cases[name + "_highs"][1]().margin
        out[f"max_margin_difference_{name}"] = float(np.abs(d).max())
    out["ms_per_step_plan3"] = plan_step_ms(plan_steps)
    out["goal_n2_gravity_us"] = GOAL_N2_GRAVITY_US
    out["goal_n4_us"] = GOAL_N4_US
    out["meets_n2_gravity_goal"] = out["us_per_grasp_n2_gravity"] <= GOAL_N2_GRAVITY_US
    out["meets_n4_goal"] = max(out["us_per_grasp_n4"], out["us_per_grasp_n4_gravity"]) <= GOAL_N4_US
    out["python"] = platform.python_version()
    out["machine"] = f"{platform.machine()}, {os.cpu_count()} CPUs"
    return out


def lines(res: dict) -> list[str]:
    """The printed table."""
    rows = [f"n-finger equilibrium, {res['material']}: µs per grasp (batched), fraction holding, LPs per grasp"]
    labels = {
        "sixteen_lines": f"n = 2, 16-line test (baseline), batch {res['n']}",
        "n2": f"n = 2, no load, batch {res['n']}",
        "n2_gravity": f"n = 2, gravity, batch {res['n']}",
    }
    for k in (3, 4):
        for tag, what in (("", "no load"), ("_gravity", "gravity")):
            labels[f"n{k}{tag}"] = f"n = {k}, {what}, batch {res['n_many']}"
            labels[f"n{k}{tag}_highs"] = f"  same, HiGHS engine, batch {res['n_reference']}"
    for key, label in labels.items():
        row = f"  {label:40s} {res['us_per_grasp_' + key]:12.2f} µs   {res['holds_fraction_' + key]:6.1%} hold"
        if "lps_per_grasp_" + key in res:
            row += f"   {res['lps_per_grasp_' + key]:6.1f} LPs"
        if "pivots_per_grasp_" + key in res:
            row += f" {res['pivots_per_grasp_' + key]:7.1f} pivots"
        if "max_margin_difference_" + key in res:
            row += f"   engines agree to {res['max_margin_difference_' + key]:.1e} rad"
        rows.append(row)
    rows.append(f"  three-finger plan step (every step checked):  {res['ms_per_step_plan3']:.1f} ms")
    if "first_call_cold_s" in res:
        rows.append(
            f"  first n >= 3 call of a process, cold cache (numba import + compile): {res['first_call_cold_s']:.2f} s"
        )
    if "first_call_s" in res:
        rows.append(
            f"  first n >= 3 call of a process, warm cache (numba import + cache load): {res['first_call_s']:.2f} s"
        )
    rows.append(
        f"  goals: n = 2 gravity <= {GOAL_N2_GRAVITY_US:g} µs ({'met' if res['meets_n2_gravity_goal'] else 'NOT met'}),"
        f" n = 4 <= {GOAL_N4_US:g} µs ({'met' if res['meets_n4_goal'] else 'NOT met'})"
    )
    rows.append(f"  machine: {res['machine']}, Python {res['python']}")
    return rows


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=20_000, help="two-finger batch (default 2e4)")
    p.add_argument("--n-many", type=int, default=200, help="three- and four-finger batch (default 200)")
    p.add_argument("--n-reference", type=int, default=10, help="of them, with the HiGHS engine (default 10)")
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--plan-steps", type=int, default=4, help="k of the plan-step figure (default 4)")
    p.add_argument("--spread", type=float, default=0.2, help="two fingers: ± rad about the start")
    p.add_argument("--spread-many", type=float, default=0.1, help="three/four fingers: ± rad about the ring start")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--material", default="dragon-skin-30")
    p.add_argument(
        "--first-call",
        choices=("both", "warm", "none"),
        default="both",
        help="fresh-interpreter first n = 3 call: cold cache (compile) and warm (cache load), warm only, or none",
    )
    p.add_argument("--json", action="store_true", help="print a JSON object on the last line")
    args = p.parse_args(argv)
    if min(args.n, args.n_many, args.repeat, args.plan_steps) < 1 or not 1 <= args.n_reference <= args.n_many:
        p.error("expected --n, --n-many, --repeat, --plan-steps >= 1, 1 <= --n-reference <= --n-many")
    res = run(
        args.n,
        args.n_many,
        args.n_reference,
        args.repeat,
        args.spread,
        args.spread_many,
        args.seed,
        args.material,
        args.plan_steps,
    )
    if args.first_call == "both":
        res["first_call_cold_s"] = first_call_s(cold=True)
    if args.first_call != "none":
        res["first_call_s"] = first_call_s(cold=False)
    print("\n".join(lines(res)))
    if args.json:
        print(json.dumps(res))
    return 0


if __name__ == "__main__":
    sys.exit(main())
