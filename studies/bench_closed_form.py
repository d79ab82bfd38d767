"""Benchmark of the closed-form finger positioning (issue 2 §6). A script, not a timed test.

Prints, for one finger (default: the prototype's finger A):

- ns per finger-solution of ``closed_form_batch`` (on the module's threads, ``workers``, and
  on one: ``batch_ns_per_solution_one_thread``, ``ratio_to_floor_one_thread``) on a batch of
  ``--n`` reachable targets (default 10^6), each solved on all four branches (θ1 × elbow), checked against the joint
  limits, and the branch nearest a per-target ``q_near`` chosen: the planner's use
  (``batch_ns_per_solution``); and the same with every branch's joints returned as well
  (``branches=True``, 128 more bytes of output a target: ``batch_ns_per_solution_with_branch_q``);
- µs per single ``closed_form`` call with ``q_near`` (``single_call_us``), and the same call with
  its ``solution.q`` read (``single_call_read_us``: the solution is made with the result, the other
  branches on first read);
- µs per solution of a Pinocchio iterative IK baseline on ``--n-iterative`` of the same
  targets: damped least squares on the contact frame with the 4-D task (contact position,
  distal angle ω), ``pin.computeFrameJacobian`` (which runs the forward kinematics) per
  evaluation, adaptive damping, started from the middle of the joint ranges (and restarted
  from random configurations when it stalls) and run until the task error is below 1e-10;
- the ratio of the iterative time per solution to the batch time per solution;
- the machine's floor for the batch: ns per target of the 11 transcendental passes the kernel
  needs (3 ``np.sqrt``, 7 ``np.arctan2``, 1 ``np.tan``), vectorised by numpy on arrays of the
  solver's chunk size, and ``ratio_to_floor`` = batch / floor (issue 12's goal: <= 3). The
  floor is kept as it was defined for the numpy kernel: the compiled one calls ``sin`` and
  ``cos`` of ω where that one took a tangent, and the FK check's four ``cos`` and ``sin`` a
  target are not in it;
- the first call of a fresh interpreter less its second, single and batch: numba's import and
  the kernels' compilation (``first_call_cold_s``, ``first_batch_call_cold_s``: the child's
  ``NUMBA_CACHE_DIR`` an empty temporary directory) or their cache load (``first_call_s``,
  ``first_batch_call_s``); ``--first-call warm`` skips the cold ones, ``none`` all four.

``--old REV``: the single call of the package at git revision REV (``studies/old_code.py``)
and of this one on the same targets, interleaved in this process, CPU time of the thread,
medians: ``old_single_call_us`` / ``new_single_call_us`` (and ``*_read_us``, reading
``solution.q`` too), and ``kernel_call_us``: the compiled call each new call makes (the numeric
checks, the core, the FK check of the answer: ``core.SINGLE`` through its entry point, as
``closed_form`` calls it), the share of a call that is not Python.

Targets: ``--n-unique`` (default 20 000) configurations drawn uniformly within the joint limits
(seed ``--seed``) give, through Pinocchio FK, contact points and distal angles; the batch tiles
them up to ``--n`` (the numpy kernel's cost does not depend on the values). Each timing is the
best of ``--repeat`` runs. ``--json`` prints the figures as one JSON object on the last line.

    python studies/bench_closed_form.py            # table
    python studies/bench_closed_form.py --json     # table, then one JSON line
    python studies/bench_closed_form.py --n 20000  # quick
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
from collections.abc import Sequence
from importlib import import_module

import numpy as np
import pinocchio as pin

import graspopt
from graspopt.model.hand import Hand, load_hand
from graspopt.solvers.closed_form import _CHUNK, closed_form, closed_form_batch

#: The IK baseline's stopping rule: max |task error| (m for the position, rad for ω).
IK_TOLERANCE = 1e-10
#: Initial damping λ of the least-squares step; adapted Levenberg-Marquardt style (÷3 after a
#: step that lowers the error, ×4 and retry after one that does not).
IK_DAMPING = 1e-3
#: Largest joint step per iteration [rad], so that the first steps from far away stay sane.
IK_MAX_STEP = 1.0
IK_MAX_ITERATIONS = 300
#: Restarts from random configurations within the limits after a run that stalls in a local
#: minimum (a 4-joint finger has them: e.g. a contact behind the yaw axis, started in front).
IK_RESTARTS = 5


def make_targets(hand: Hand, finger: str, n_unique: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Configurations within limits and, by Pinocchio FK, their contact points and distal angles."""
    rng = np.random.default_rng(seed)
    f = hand.finger(finger)
    qs = rng.uniform(hand.lower, hand.upper, size=(n_unique, hand.nq))
    data = hand.model.createData()
    points = np.empty((n_unique, 3))
    omegas = np.empty(n_unique)
    for i, q in enumerate(qs):
        pin.framesForwardKinematics(hand.model, data, q)
        points[i] = data.oMf[f.contact_frame_id].translation
        omegas[i] = hand.distal_angle(f, q)
    return qs, points, omegas


def best_time(fn, repeat: int) -> float:  # noqa: ANN001
    """Best wall time of ``repeat`` calls of ``fn`` [s]."""
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


class DampedLeastSquaresIK:
    """Iterative IK on Pinocchio: contact position and distal angle of one finger (4-D task)."""

    def __init__(self, hand: Hand, finger: str) -> None:
        self.hand = hand
        self.model = hand.model
        self.data = hand.model.createData()
        self.f = hand.finger(finger)
        pf = hand.paper_finger(finger)
        self.e_x, self.e_y, self.e_z = pf.e_x, pf.e_y, pf.e_z  # in joint 1's frame
        self.idx = list(self.f.q_indices)
        self.lower, self.upper = hand.lower, hand.upper

    def task(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Task value (contact point [m], ω [rad]) and its (4, 4) Jacobian in the finger's joints."""
        m, d, f = self.model, self.data, self.f
        # computeFrameJacobian runs the forward kinematics of the frame's supporting joints
        # and updates data.oMi / data.oMf[frame] on the way (what framesForwardKinematics
        # would give for these frames), so one call per evaluation suffices.
        J6 = pin.computeFrameJacobian(m, d, q, f.contact_frame_id, pin.LOCAL_WORLD_ALIGNED)[:, self.idx]
        R1 = d.oMi[f.joint_ids[0]].rotation
        c = d.oMf[f.contact_frame_id].translation
        dist = c - d.oMi[f.joint_ids[-1]].translation
        omega = math.atan2(float(dist @ (R1 @ self.e_z)), float(dist @ (R1 @ self.e_x)))
        # ω is the in-plane angle of L4 from e_x towards e_z: it falls at the rate of L4's
        # angular velocity about e_y (a right-handed turn about e_y moves e_z towards e_x).
        J = np.vstack([J6[:3], -(R1 @ self.e_y) @ J6[3:]])
        return np.append(c, omega), J

    def error(self, q: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Task error (target − current, ω wrapped) and the Jacobian at ``q``."""
        x, J = self.task(q)
        err = target - x
        err[3] = math.remainder(err[3], 2 * math.pi)
        return err, J

    def descend(self, q0: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, int, bool]:
        """One damped least-squares run from ``q0``; returns (q, iterations, converged)."""
        q = q0.copy()
        lam = IK_DAMPING
        err, J = self.error(q, target)
        for it in range(IK_MAX_ITERATIONS):
            if np.max(np.abs(err)) < IK_TOLERANCE:
                return q, it, True
            Jf = J
            while True:
                step = Jf.T @ np.linalg.solve(Jf @ Jf.T + lam * lam * np.eye(4), err)
                scale = float(np.max(np.abs(step)))
                if scale > IK_MAX_STEP:
                    step *= IK_MAX_STEP / scale
                trial = q.copy()
                trial[self.idx] += step
                err2, J2 = self.error(trial, target)
                if np.linalg.norm(err2) < np.linalg.norm(err):
                    q, err, J = trial, err2, J2
                    lam = max(lam / 3.0, 1e-9)
                    break
                lam *= 4.0
                if lam > 1e3:  # no descent direction left: a local minimum
                    return q, it, False
        return q, IK_MAX_ITERATIONS, False

    def solve(
        self, q0: np.ndarray, point: np.ndarray, omega: float, rng: np.random.Generator
    ) -> tuple[np.ndarray, int, bool]:
        """Descend from ``q0``, then from random configurations; returns (q, iterations, converged)."""
        target = np.append(point, omega)
        total = 0
        start = q0
        for _ in range(1 + IK_RESTARTS):
            q, its, ok = self.descend(start, target)
            total += its
            if ok:
                return q, total, True
            start = rng.uniform(self.lower, self.upper)
        return q, total, False


def transcendental_floor_ns(n: int, repeat: int, seed: int) -> float:
    """ns per target of the kernel's 11 transcendental passes, numpy-vectorised, chunk by chunk."""
    rng = np.random.default_rng(seed)
    m = min(n, _CHUNK)
    a, b = rng.uniform(0.1, 1.0, m), rng.uniform(-1.0, 1.0, m)
    out = np.empty(m)
    chunks = -(-n // m)

    def passes() -> None:
        for _ in range(chunks):
            for _ in range(3):
                np.sqrt(a, out=out)
            for _ in range(7):
                np.arctan2(b, a, out=out)
            np.tan(b, out=out)

    return best_time(passes, repeat) / (chunks * m) * 1e9


_FIRST_CALL = """
import time, numpy as np, graspopt
from graspopt.solvers.closed_form import closed_form, closed_form_batch
hand = graspopt.load_hand("prototype")
q = hand.neutral()
point, omega = hand.contact_points(q)["A"], hand.distal_angle("A", q)
times = []
for _ in range(2):
    t0 = time.perf_counter()
    if BATCH:
        closed_form_batch(hand, "A", np.tile(point, (10, 1)), np.full(10, omega), q_near=q)
    else:
        closed_form(hand, "A", point, omega, q_near=q).solution.q
    times.append(time.perf_counter() - t0)
print(times[0] - times[1])
"""


def first_call_s(cold: bool, batch: bool) -> float:
    """A fresh interpreter's first closed form less its second [s] (numba import, compile or cache load)."""
    env = dict(os.environ)
    with tempfile.TemporaryDirectory() as cache:
        if cold:  # the child's cache only: an empty directory of its own
            env["NUMBA_CACHE_DIR"] = cache
        code = _FIRST_CALL.replace("BATCH", str(batch))
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    return float(done.stdout.strip().splitlines()[-1])


def old_and_new_single_us(rev: str, args: argparse.Namespace, n_calls: int) -> dict[str, object]:
    """µs of thread CPU time per single call with q_near, the package at ``rev`` and this one, interleaved."""
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import old_code

    figures = {}
    for tag, pkg in (("old", old_code.load(rev)), ("new", graspopt)):
        go = import_module(pkg.__name__)
        cf = import_module(pkg.__name__ + ".solvers.closed_form")
        hand = go.load_hand(args.hand)
        finger = args.finger or hand.fingers[0].name
        qs, points, omegas = make_targets(hand, finger, n_calls, args.seed)

        def singles(cf=cf, hand=hand, finger=finger, qs=qs, points=points, omegas=omegas) -> float:  # noqa: ANN001
            t0 = time.thread_time()
            for i in range(len(qs)):
                cf.closed_form(hand, finger, points[i], omegas[i], q_near=qs[i])
            return (time.thread_time() - t0) / len(qs) * 1e6

        def reads(cf=cf, hand=hand, finger=finger, qs=qs, points=points, omegas=omegas) -> float:  # noqa: ANN001
            t0 = time.thread_time()
            for i in range(len(qs)):
                cf.closed_form(hand, finger, points[i], omegas[i], q_near=qs[i]).solution.q  # noqa: B018
            return (time.thread_time() - t0) / len(qs) * 1e6

        figures[f"{tag}_single_call_us"] = singles
        figures[f"{tag}_single_call_read_us"] = reads
    # The compiled call every single call makes (issue 12: the numeric checks, the core of all
    # four branches and the FK check of the answer through the finger's tape), on the same
    # targets: what of a call is not Python.
    from graspopt.solvers import closed_form_core as core
    from graspopt.solvers.closed_form import _solver

    hand = load_hand(args.hand)
    finger = hand.finger(args.finger or hand.fingers[0].name)
    qs, points, omegas = make_targets(hand, finger.name, n_calls, args.seed)
    single = core.SINGLE.get()
    one = single.get_overload(single.signatures[0])  # as closed_form calls it: no argument typing
    s, buf = _solver(hand, finger), np.empty(core.OUT)

    def kernel_calls() -> float:
        t0 = time.thread_time()
        for i in range(len(qs)):
            one(s.k, s.tape, points[i], float(omegas[i]), qs[i], True, buf)
        return (time.thread_time() - t0) / len(qs) * 1e6

    figures["kernel_call_us"] = kernel_calls
    out = old_code.interleaved(figures, args.repeat)
    out["old_over_new"] = out["old_single_call_us"] / out["new_single_call_us"]
    out["old_over_new_read"] = out["old_single_call_read_us"] / out["new_single_call_read_us"]
    out["old_rev"] = rev
    return out


def run(args: argparse.Namespace) -> dict[str, object]:
    hand = load_hand(args.hand)
    finger = args.finger or hand.fingers[0].name
    n_unique = min(args.n_unique, args.n)
    qs, points, omegas = make_targets(hand, finger, n_unique, args.seed)
    reps = -(-args.n // n_unique)
    P = np.tile(points, (reps, 1))[: args.n]
    W = np.tile(omegas, reps)[: args.n]
    Q = np.tile(qs, (reps, 1))[: args.n]

    closed_form_batch(hand, finger, P[:1000], W[:1000], q_near=Q[:1000], branches=True)  # warm-up
    result = {}

    def batch() -> None:
        result["out"] = closed_form_batch(hand, finger, P, W, q_near=Q)

    def batch_with_branch_q() -> None:
        closed_form_batch(hand, finger, P, W, q_near=Q, branches=True)

    t_batch = best_time(batch, args.repeat)
    cf_module = import_module("graspopt.solvers.closed_form")
    workers = cf_module._WORKERS
    cf_module._WORKERS = 1  # the same batch on one thread (the floor's passes run on one)
    try:
        t_batch_one = best_time(batch, args.repeat)
    finally:
        cf_module._WORKERS = workers
    floor_ns = transcendental_floor_ns(args.n, args.repeat, args.seed)
    t_batch_bq = best_time(batch_with_branch_q, args.repeat)
    out = result["out"]
    reachable = float(np.mean(out.reachable))
    recovered = float(np.max(np.abs(out.q - Q[:, list(hand.finger(finger).q_indices)])))

    n_single = min(args.n_single, n_unique)

    def singles() -> None:
        for i in range(n_single):
            closed_form(hand, finger, points[i], omegas[i], q_near=qs[i])

    t_single = best_time(singles, args.repeat)

    def reads() -> None:
        for i in range(n_single):
            closed_form(hand, finger, points[i], omegas[i], q_near=qs[i]).solution.q  # noqa: B018

    t_read = best_time(reads, args.repeat)

    ik = DampedLeastSquaresIK(hand, finger)
    n_it = min(args.n_iterative, n_unique)
    start = hand.neutral()
    rng = np.random.default_rng(args.seed + 1)
    iterations, converged = 0, 0
    t0 = time.perf_counter()
    for i in range(n_it):
        _, its, ok = ik.solve(start, points[i], float(omegas[i]), rng)
        iterations += its
        converged += ok
    t_iter = time.perf_counter() - t0

    batch_ns = t_batch / args.n * 1e9
    single_us = t_single / n_single * 1e6
    iter_us = t_iter / n_it * 1e6
    return {
        "hand": args.hand,
        "finger": finger,
        "n": args.n,
        "n_unique": n_unique,
        "seed": args.seed,
        "repeat": args.repeat,
        "batch_ns_per_solution": batch_ns,
        "batch_ns_per_solution_with_branch_q": t_batch_bq / args.n * 1e9,
        "floor_ns_per_target": floor_ns,
        "ratio_to_floor": batch_ns / floor_ns,
        "workers": workers,
        "batch_ns_per_solution_one_thread": t_batch_one / args.n * 1e9,
        "ratio_to_floor_one_thread": t_batch_one / args.n * 1e9 / floor_ns,
        "batch_reachable_fraction": reachable,
        "batch_max_joint_error_rad": recovered,
        "single_call_us": single_us,
        "single_call_read_us": t_read / n_single * 1e6,
        "n_single": n_single,
        "iterative_ik_us_per_solution": iter_us,
        "iterative_mean_iterations": iterations / n_it,
        "iterative_converged": converged,
        "n_iterative": n_it,
        "ratio_vs_iterative": iter_us * 1e3 / batch_ns,
        "ratio_single_vs_iterative": iter_us / single_us,
        "cpu_count": os.cpu_count(),
        "machine": platform.processor() or platform.machine(),
        "numpy": np.__version__,
        "pinocchio": pin.__version__,
        "graspopt": graspopt.__version__,
    }


def table(fig: dict[str, object]) -> str:
    rows = [
        (
            f"batch, {fig['n']:,} targets (4 branches, limits, nearest), {fig['workers']} thread(s)",
            f"{fig['batch_ns_per_solution']:.1f} ns / solution",
        ),
        (
            "  same on one thread",
            f"{fig['batch_ns_per_solution_one_thread']:.1f} ns / solution; "
            f"batch / floor = {fig['ratio_to_floor_one_thread']:.2f}",
        ),
        ("  same, every branch's joints returned", f"{fig['batch_ns_per_solution_with_branch_q']:.1f} ns / solution"),
        (
            "  floor: 11 transcendental passes (numpy)",
            f"{fig['floor_ns_per_target']:.1f} ns / target; batch / floor = {fig['ratio_to_floor']:.2f} (goal <= 3)",
        ),
        (
            "  reachable / max joint error",
            f"{100 * fig['batch_reachable_fraction']:.1f} % / {fig['batch_max_joint_error_rad']:.1e} rad",
        ),
        (
            f"single call with q_near ({fig['n_single']} calls)",
            f"{fig['single_call_us']:.2f} us / call (goal <= 4); reading solution.q too: "
            f"{fig['single_call_read_us']:.2f} us",
        ),
        (
            f"iterative DLS IK, Pinocchio ({fig['n_iterative']} targets)",
            f"{fig['iterative_ik_us_per_solution']:.1f} us / solution",
        ),
        ("  converged / mean iterations", f"{fig['iterative_converged']} / {fig['iterative_mean_iterations']:.1f}"),
        ("ratio iterative / batch", f"{fig['ratio_vs_iterative']:,.0f} x"),
        ("ratio iterative / single call", f"{fig['ratio_single_vs_iterative']:,.1f} x"),
    ]
    width = max(len(r[0]) for r in rows)
    head = (
        f"closed form, {fig['hand']} finger {fig['finger']} "
        f"({fig['cpu_count']} CPUs, numpy {fig['numpy']}, pinocchio {fig['pinocchio']})"
    )
    return "\n".join([head] + [f"  {a:<{width}}  {b}" for a, b in rows])


def main(argv: Sequence[str] | None = None) -> dict[str, object]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hand", default="prototype", help="load_hand source (default: prototype)")
    parser.add_argument("--finger", default=None, help="finger name (default: the hand's first)")
    parser.add_argument("--n", type=int, default=1_000_000, help="batch size (default 10^6)")
    parser.add_argument("--n-unique", type=int, default=20_000, help="distinct targets from FK (default 20000)")
    parser.add_argument("--n-single", type=int, default=2_000, help="single calls timed (default 2000)")
    parser.add_argument("--n-iterative", type=int, default=200, help="targets for the iterative IK (default 200)")
    parser.add_argument("--repeat", type=int, default=5, help="best of this many runs (default 5)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", action="store_true", help="print the figures as JSON on the last line")
    parser.add_argument(
        "--first-call",
        choices=("both", "warm", "none"),
        default="both",
        help="fresh-interpreter first single and batch calls: cold cache (compile) and warm, warm only, or none",
    )
    parser.add_argument("--old", metavar="REV", default=None, help="also time single calls of the package at git REV")
    args = parser.parse_args(argv)
    for key in ("n", "n_unique", "n_single", "n_iterative", "repeat"):
        if getattr(args, key) < 1:
            parser.error(f"--{key.replace('_', '-')}: expected >= 1, got {getattr(args, key)}")
    fig = run(args)
    print(table(fig))
    if args.first_call != "none":
        kinds = (("cold", True), ("warm", False)) if args.first_call == "both" else (("warm", False),)
        for kind, cold in kinds:
            for batch in (False, True):
                key = f"first_{'batch_' if batch else ''}call{'_cold' if cold else ''}_s"
                fig[key] = first_call_s(cold, batch)
                what = "batch" if batch else "single"
                how = "numba import + compile" if cold else "numba import + cache load"
                print(f"  first {what} call of a process, {kind} cache ({how}): {fig[key]:.2f} s")
    if args.old:
        fig["old_and_new"] = ab = old_and_new_single_us(args.old, args, min(args.n_single, 1000))
        print(
            f"  single call with q_near, old ({args.old}) against new, same process, thread CPU time: "
            f"old {ab['old_single_call_us']:.2f} us, new {ab['new_single_call_us']:.2f} us "
            f"({ab['old_over_new']:.2f}x); of which the compiled call (checks, core, FK check) "
            f"{ab['kernel_call_us']:.2f} us"
        )
        print(
            f"  the same, reading solution.q: old {ab['old_single_call_read_us']:.2f} us, "
            f"new {ab['new_single_call_read_us']:.2f} us ({ab['old_over_new_read']:.2f}x)"
        )
    if args.json:
        print(json.dumps(fig))
    return fig


if __name__ == "__main__":
    main()
