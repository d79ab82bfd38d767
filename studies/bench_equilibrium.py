"""Benchmark of the grasp equilibrium test (issue 3 §5): µs per grasp, batched.

Times, on the prototype hand at a batch of ``--n`` seeded configurations near the paper's
start (:func:`graspopt.initial_grasp` with the 70 mm sphere; every joint drawn uniformly
within ±``--spread`` rad of the start and inside its limits):

- ``with_fk``: ``graspopt.equilibrium(hand, Q, material)`` — forward kinematics of the
  contact frames and the 16-line test, the whole batch in one call: **wall time, the batch in
  chunks on every usable CPU** (``threads``: :data:`graspopt.model.workers.WORKERS`, 2 on the
  development machine); ``with_fk_one_thread``: the same kernel in one chunk on the calling
  thread (``pair_fk.Prepared.batch(Q, threads=1)``), printed beside it;
- ``contact_frames``: the FK part alone;
- ``without_fk``: the array-level :func:`graspopt.contact.cones.pair_equilibrium` on the
  precomputed contact frames;
- ``baseline``: in the same process, a Python loop over ``--baseline-n`` of the same
  configurations: Pinocchio's ``framesForwardKinematics``, the two contact frames read from
  its placements, and the single-configuration ``pair_equilibrium`` call; and a second loop of
  single-configuration ``graspopt.equilibrium(hand, q, material)`` calls.

Each figure is the fastest of ``--repeat`` runs (after one warm-up), divided by the batch
size. The baseline's results are checked against the batch's on the same configurations.
The goal of the issue is ``with_fk <= 2 µs`` per grasp for a batch of 10^5 (issue 12: 0.3 µs;
one configuration <= 5 µs).

- ``single_call_us``: one ``graspopt.equilibrium(hand, q, material)`` (the loop of single
  calls above, per call), and ``single_call_kernel_us``: the compiled call it makes (forward
  kinematics of both fingers and the 16 lines for margin, verdict and best line,
  :func:`graspopt.contact.lines.one_fk_lean_kernel`; the result's pair is made on first read)
  alone, with ``single_call_empty_us``, a Python call of a function that does nothing (as many
  arguments), for the floor of the interpreter; ``single_call_full_kernel_us``: the kernel that
  also writes the points and per-line flags (:func:`graspopt.contact.lines.evaluate_one_fk`);
- ``first_call_s``: a fresh interpreter's first batch call, less its second: numba's import
  and the kernels' compilation (``first_call_cold_s``, the cache emptied first into a
  temporary ``NUMBA_CACHE_DIR`` of the child only) or their cache load (``first_call_s``);
  ``first_single_call_s``: the same for a fresh interpreter's first single call (warm cache);
- ``--old REV``: the same figures of the package at git revision REV (``studies/old_code.py``),
  interleaved with the current one's in this process, CPU time of the thread, medians:
  ``old_*`` / ``new_*`` keys and their ratio.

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
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from importlib import import_module

import numpy as np
import pinocchio as pin

import graspopt
from graspopt.contact.cones import pair_equilibrium
from graspopt.contact.equilibrium import _pair
from graspopt.contact.fingertips import contact_frames
from graspopt.contact.frames import ContactFrame
from graspopt.model import workers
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


_FIRST_CALL = """
import time, numpy as np, graspopt
hand = graspopt.load_hand("prototype")
Q = np.tile(graspopt.initial_grasp(hand, graspopt.Sphere()).q, (ROWS, 1))
if ROWS == 1:
    Q = Q[0]
times = []
for _ in range(2):
    t0 = time.perf_counter()
    graspopt.equilibrium(hand, Q, "dragon-skin-30")
    times.append(time.perf_counter() - t0)
print(times[0] - times[1])
"""


def first_call_s(cold: bool, single: bool = False) -> float:
    """A fresh interpreter's first equilibrium less its second [s] (numba import, compile or cache load).

    A batch of 10 configurations, or one configuration with ``single``.
    """
    env = dict(os.environ)
    code = _FIRST_CALL.replace("ROWS", "1" if single else "10")
    with tempfile.TemporaryDirectory() as cache:
        if cold:  # the child's cache only: an empty directory of its own
            env["NUMBA_CACHE_DIR"] = cache
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    return float(done.stdout.strip().splitlines()[-1])


def single_call_parts(hand: Hand, q: np.ndarray, contact: object, n: int = 2000) -> dict[str, float]:
    """The compiled call of one ``equilibrium(hand, q, contact)`` alone, and an empty Python call [µs, best of 5]."""
    p = _pair(hand, contact, None)
    out = np.empty(96)
    full = (p.tape, q, p.lam_f, p.r, 1e-18, -5e-324, out)

    def nothing(*_: object) -> None:
        return None

    def per_call(fn: Callable[..., object], args: tuple) -> float:
        best = math.inf
        for _ in range(5):
            t0 = time.perf_counter()
            for _ in range(n):
                fn(*args)
            best = min(best, time.perf_counter() - t0)
        return best / n * 1e6

    per_call(p.lean_kernel, (p.packed, q))  # warm
    return {
        "single_call_kernel_us": per_call(p.lean_kernel, (p.packed, q)),
        "single_call_full_kernel_us": per_call(p.kernel, full),
        "single_call_empty_us": per_call(nothing, (p.packed, q)),
    }


def process_us(fn: Callable[[], object]) -> float:
    """CPU time of the process (every thread: the batch's workers too) of one call of ``fn`` [µs]."""
    t0 = time.process_time()
    fn()
    return (time.process_time() - t0) * 1e6


def wall_us(fn: Callable[[], object]) -> float:
    """Wall time of one call of ``fn`` [µs]."""
    t0 = time.perf_counter()
    fn()
    return (time.perf_counter() - t0) * 1e6


def old_and_new(rev: str, n: int, repeat: int, spread: float, seed: int, material: str) -> dict:
    """Single call and batch with FK of the package at ``rev`` and of this one, interleaved (thread CPU time)."""
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import old_code

    figures = {}
    for tag, pkg in (("old", old_code.load(rev)), ("new", graspopt)):
        go = import_module(pkg.__name__)
        hand = go.load_hand("prototype")
        q0 = go.initial_grasp(hand, go.Sphere()).q
        contact = go.resolve_contact(material)
        Q = configurations(hand, q0, n, spread, seed)
        figures[f"{tag}_single_call_us"] = lambda go=go, h=hand, q=q0, c=contact: old_code.thread_us(
            lambda: go.equilibrium(h, q, c), 1000
        )
        figures[f"{tag}_us_per_grasp_with_fk"] = lambda go=go, h=hand, Q=Q, c=contact: (
            process_us(lambda: go.equilibrium(h, Q, c)) / len(Q)
        )
        figures[f"{tag}_us_per_grasp_with_fk_wall"] = lambda go=go, h=hand, Q=Q, c=contact: (
            wall_us(lambda: go.equilibrium(h, Q, c)) / len(Q)
        )
    out = old_code.interleaved(figures, repeat)
    for key in ("single_call_us", "us_per_grasp_with_fk", "us_per_grasp_with_fk_wall"):
        out[f"old_over_new_{key}"] = out[f"old_{key}"] / out[f"new_{key}"]
    out["old_rev"] = rev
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
    prepared = _pair(hand, contact, None)
    t_with_1 = best_time(lambda: prepared.batch(Q, threads=1), repeat)
    t_with_n = best_time(lambda: prepared.batch(Q), repeat)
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
        "us_per_grasp_with_fk": with_fk,  # wall, on `threads` threads
        "threads": workers.WORKERS,
        "us_per_grasp_with_fk_one_thread": t_with_1 / n * us,  # the kernel in one chunk, calling thread
        "us_per_grasp_with_fk_kernel_threads": t_with_n / n * us,  # the same, default threads (no checks)
        "us_per_grasp_without_fk": t_without / n * us,
        "us_per_grasp_contact_frames": t_frames / n * us,
        "baseline_n": m,
        "us_per_grasp_baseline_pinocchio_loop": t_loop / m * us if m else math.nan,
        "us_per_grasp_baseline_single_calls": t_single / m * us if m else math.nan,
        "single_call_us": t_single / m * us if m else math.nan,  # equilibrium(hand, q, material), one q
        **single_call_parts(hand, start.q, contact),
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
    p.add_argument("--old", metavar="REV", default=None, help="also time the package at git revision REV")
    p.add_argument(
        "--first-call",
        choices=("both", "warm", "none"),
        default="both",
        help="fresh-interpreter first batch call: cold cache (compile) and warm (cache load), warm only, or none",
    )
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
        f"  with FK (equilibrium(hand, Q, material)):   {res['us_per_grasp_with_fk']:8.3f} µs/grasp wall on "
        f"{res['threads']} threads  (goal <= {GOAL_US_WITH_FK:g}: {'met' if res['meets_goal'] else 'NOT met'}; "
        f"issue 12: <= 0.3)"
    )
    print(
        f"    the same kernel on one thread:            {res['us_per_grasp_with_fk_one_thread']:8.3f} µs/grasp"
        f"  (on {res['threads']} threads: {res['us_per_grasp_with_fk_kernel_threads']:.3f}; "
        f"{res['us_per_grasp_with_fk_one_thread'] / res['us_per_grasp_with_fk_kernel_threads']:.2f}x)"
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
        f"    of which the compiled FK + 16 lines:       {res['single_call_kernel_us']:8.3f} µs/call"
        f" (an empty Python call: {res['single_call_empty_us']:.3f} µs; the kernel writing points and flags:"
        f" {res['single_call_full_kernel_us']:.3f})"
    )
    print(
        f"  baseline agrees with the batch: {res['baseline_agrees']} "
        f"(max margin difference {res['baseline_max_margin_difference_rad']:.2e} rad)"
    )
    if args.first_call != "none":
        if args.first_call == "both":
            res["first_call_cold_s"] = first_call_s(cold=True)
            print(
                f"  first batch call of a process, cold cache (numba import + compile): "
                f"{res['first_call_cold_s']:.2f} s"
            )
        res["first_call_s"] = first_call_s(cold=False)
        print(f"  first batch call of a process, warm cache (numba import + cache load): {res['first_call_s']:.2f} s")
        res["first_single_call_s"] = first_call_s(cold=False, single=True)
        print(f"  first single call of a process, warm cache: {res['first_single_call_s']:.2f} s")
    if args.old:
        res["old_and_new"] = ab = old_and_new(args.old, args.n, args.repeat, args.spread, args.seed, args.material)
        print(
            f"  old ({args.old}) against new, same process, medians of {args.repeat}: the single call in thread "
            f"CPU time, the batch in CPU time of all threads and in wall time:"
        )
        for key, unit in (
            ("single_call_us", "µs/call"),
            ("us_per_grasp_with_fk", "µs/grasp with FK, CPU"),
            ("us_per_grasp_with_fk_wall", "µs/grasp with FK, wall"),
        ):
            print(
                f"    {key:24s} old {ab['old_' + key]:9.3f}  new {ab['new_' + key]:9.3f} {unit}"
                f"  ({ab['old_over_new_' + key]:.2f}x)"
            )
    if args.nfinger:  # issue 11 §4: the n-finger model beside the 16-line figure, same process
        sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
        import bench_wrench

        res["nfinger"] = bench_wrench.run(
            n=args.n,
            n_many=args.nfinger,
            n_ref=min(10, args.nfinger),
            repeat=args.repeat,
            spread=args.spread,
            spread_many=0.1,
            seed=args.seed,
            material=args.material,
        )
        print("\n".join(bench_wrench.lines(res["nfinger"])))
    if args.json:
        print(json.dumps(res))
    return 0 if res["baseline_agrees"] else 1


if __name__ == "__main__":
    sys.exit(main())
