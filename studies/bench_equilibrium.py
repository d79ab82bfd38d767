"""Benchmark of the grasp equilibrium test (issue 3 §5): µs per grasp, batched.

Times, on the prototype hand at a batch of ``--n`` seeded configurations near the paper's
start (:func:`graspopt.initial_grasp` with the 70 mm sphere; every joint drawn uniformly
within ±``--spread`` rad of the start and inside its limits):

- ``with_fk``: ``graspopt.equilibrium(hand, Q, material)`` — forward kinematics of the
  contact frames (:func:`graspopt.contact.fingertips.contact_frames`) and the 16-line test, the whole
  batch in one call;
- ``contact_frames``: the FK part alone;
- ``without_fk``: the array-level :func:`graspopt.contact.cones.pair_equilibrium` on the
  precomputed contact frames;
- ``baseline``: in the same process, a Python loop over ``--baseline-n`` of the same
  configurations: Pinocchio's ``framesForwardKinematics``, the two contact frames read from
  its placements, and the single-configuration ``pair_equilibrium`` call; and a second loop of
  single-configuration ``graspopt.equilibrium(hand, q, material)`` calls.

Each figure is the fastest of ``--repeat`` runs (after one warm-up), divided by the batch
size. The baseline's results are checked against the batch's on the same configurations.
The goal of the issue is ``with_fk <= 2 µs`` per grasp for a batch of 10^5.

Usage::

    python studies/bench_equilibrium.py               # n = 1e5
    python studies/bench_equilibrium.py --n 1000 --json
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import time
from collections.abc import Callable

import numpy as np
import pinocchio as pin

import graspopt
from graspopt.contact.cones import pair_equilibrium
from graspopt.contact.fingertips import contact_frames
from graspopt.contact.frames import ContactFrame
from graspopt.model.hand import Hand
from graspopt.model.structure import joint_axis

GOAL_US_WITH_FK = 2.0  # [µs per grasp] issue 3 §5: "goal <= 2 µs per grasp with FK in batch"


def configurations(hand: Hand, q0: np.ndarray, n: int, spread: float, seed: int) -> np.ndarray:
    """``n`` configurations, each joint uniform in ``[q0 - spread, q0 + spread]`` ∩ limits [rad]."""
    lo = np.maximum(hand.lower, q0 - spread)
    hi = np.minimum(hand.upper, q0 + spread)
    rng = np.random.default_rng(seed)
    return lo + (hi - lo) * rng.random((n, hand.nq))


def best_time(fn: Callable[[], object], repeat: int) -> float:
    """The fastest of ``repeat`` runs of ``fn`` after one warm-up run [s]."""
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def pinocchio_frames(hand: Hand, data: pin.Data, axes: dict[str, np.ndarray], q: np.ndarray) -> dict[str, ContactFrame]:
    """The contact frames at one ``q`` from Pinocchio's placements (the baseline's FK).

    ``axes``: each finger's last joint axis in its own frame.
    """
    pin.framesForwardKinematics(hand.model, data, q)
    out = {}
    for f in hand.fingers:
        c = data.oMf[f.contact_frame_id].translation
        joint = data.oMi[f.joint_ids[-1]]
        d = c - joint.translation
        d = d / np.linalg.norm(d)
        n = np.cross(joint.rotation @ axes[f.name], d)
        out[f.name] = ContactFrame(c, n / np.linalg.norm(n), d)
    return out


def run(n: int, repeat: int, baseline_n: int, spread: float, seed: int, material: str) -> dict:
    """Run the benchmark; return the figures (µs per grasp) and the set-up."""
    hand = graspopt.load_hand("prototype")
    start = graspopt.initial_grasp(hand, graspopt.Sphere())
    contact = graspopt.resolve_contact(material)
    mu, r = contact.friction_coefficient, contact.clearance_radius
    Q = configurations(hand, start.q, n, spread, seed)
    a, b = (f.name for f in hand.fingers)

    t_with = best_time(lambda: graspopt.equilibrium(hand, Q, contact), repeat)
    t_frames = best_time(lambda: contact_frames(hand, Q), repeat)
    frames = contact_frames(hand, Q)
    t_without = best_time(lambda: pair_equilibrium(frames[a], frames[b], mu, r), repeat)
    batch = graspopt.equilibrium(hand, Q, contact)

    m = min(baseline_n, n)
    data = hand.model.createData()
    axes = {f.name: joint_axis(hand.model, f.joint_ids[-1]) for f in hand.fingers}

    def loop_pinocchio() -> list:
        out = []
        for q in Q[:m]:
            fr = pinocchio_frames(hand, data, axes, q)
            out.append(pair_equilibrium(fr[a], fr[b], mu, r))
        return out

    def loop_single() -> list:
        return [graspopt.equilibrium(hand, q, contact) for q in Q[:m]]

    t_loop = best_time(loop_pinocchio, max(1, repeat // 2))
    t_single = best_time(loop_single, max(1, repeat // 2))
    loop = loop_pinocchio()
    holds_loop = np.array([bool(x.holds) for x in loop])
    margin_loop = np.array([float(x.margin) for x in loop])
    agree = bool(np.array_equal(holds_loop, batch.holds[:m]))
    margin_diff = float(np.max(np.abs(margin_loop - batch.margin[:m]))) if m else 0.0

    us = 1e6
    with_fk = t_with / n * us
    return {
        "n": n,
        "repeat": repeat,
        "seed": seed,
        "spread_rad": spread,
        "material": contact.material.name,
        "friction_coefficient": mu,
        "clearance_radius_m": r,
        "holds_fraction": float(np.mean(batch.holds)),
        "us_per_grasp_with_fk": with_fk,
        "us_per_grasp_without_fk": t_without / n * us,
        "us_per_grasp_contact_frames": t_frames / n * us,
        "baseline_n": m,
        "us_per_grasp_baseline_pinocchio_loop": t_loop / m * us if m else math.nan,
        "us_per_grasp_baseline_single_calls": t_single / m * us if m else math.nan,
        "single_call_us": t_single / m * us if m else math.nan,  # equilibrium(hand, q, material), one q
        "speedup_vs_pinocchio_loop": (t_loop / m) / (t_with / n) if m else math.nan,
        "speedup_vs_single_calls": (t_single / m) / (t_with / n) if m else math.nan,
        "baseline_agrees": agree,
        "baseline_max_margin_difference_rad": margin_diff,
        "goal_us_per_grasp_with_fk": GOAL_US_WITH_FK,
        "meets_goal": with_fk <= GOAL_US_WITH_FK,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "machine": f"{platform.machine()}, {os.cpu_count()} CPUs",
    }


def main(argv: list[str] | None = None) -> int:
    """Command line: print the figures; ``--json`` adds one JSON object on the last line."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=100_000, help="batch size (default 1e5)")
    p.add_argument("--repeat", type=int, default=7, help="timed runs per figure (best kept)")
    p.add_argument("--baseline-n", type=int, default=2000, help="configurations in the Python loops")
    p.add_argument("--spread", type=float, default=0.2, help="half-width of the sampling box [rad]")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--material", default="dragon-skin-30")
    p.add_argument("--json", action="store_true", help="print a JSON object on the last line")
    p.add_argument(
        "--nfinger", type=int, default=0, metavar="N", help="also time n = 2, 3, 4 (bench_wrench.py), batch N"
    )
    args = p.parse_args(argv)
    if args.n < 1 or args.repeat < 1 or args.baseline_n < 0:
        p.error("expected --n >= 1, --repeat >= 1 and --baseline-n >= 0")
    res = run(args.n, args.repeat, args.baseline_n, args.spread, args.seed, args.material)
    print(
        f"prototype, {res['material']}, batch of {res['n']} configurations (seed {res['seed']}), "
        f"{res['holds_fraction']:.1%} hold"
    )
    print(
        f"  with FK (equilibrium(hand, Q, material)):   {res['us_per_grasp_with_fk']:8.3f} µs/grasp"
        f"  (goal <= {GOAL_US_WITH_FK:g}: {'met' if res['meets_goal'] else 'NOT met'})"
    )
    print(f"    of which contact_frames(hand, Q):         {res['us_per_grasp_contact_frames']:8.3f} µs/grasp")
    print(f"  without FK (pair_equilibrium on frames):    {res['us_per_grasp_without_fk']:8.3f} µs/grasp")
    print(
        f"  baseline, loop of Pinocchio FK + single call ({res['baseline_n']}): "
        f"{res['us_per_grasp_baseline_pinocchio_loop']:8.3f} µs/grasp "
        f"(batch is {res['speedup_vs_pinocchio_loop']:.0f}x faster)"
    )
    print(
        f"  baseline, loop of single equilibrium calls ({res['baseline_n']}): "
        f"{res['us_per_grasp_baseline_single_calls']:8.3f} µs/grasp "
        f"(batch is {res['speedup_vs_single_calls']:.0f}x faster)"
    )
    print(f"  single configuration, equilibrium(hand, q, material): {res['single_call_us']:8.3f} µs/call (goal <= 5)")
    print(
        f"  baseline agrees with the batch: {res['baseline_agrees']} "
        f"(max margin difference {res['baseline_max_margin_difference_rad']:.2e} rad)"
    )
    if args.nfinger:  # issue 11 §4: the n-finger model beside the 16-line figure, same process
        sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
        import bench_wrench

        res["nfinger"] = bench_wrench.run(args.n, args.nfinger, args.repeat, args.spread, 0.1, args.seed, args.material)
        print("\n".join(bench_wrench.lines(res["nfinger"])))
    if args.json:
        print(json.dumps(res))
    return 0 if res["baseline_agrees"] else 1


if __name__ == "__main__":
    sys.exit(main())
