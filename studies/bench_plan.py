"""Benchmark: planning the paper's tasks, and one θ1-continuation boundary.

- wall time to plan every paper task (4 tasks × 2 objects × 3 materials) with the closed form
  and with CasADi (initial grasps computed once per object, outside the timing);
- the median time of one θ1-continuation boundary at 0.01° (finger A, upper end, main
  domain), with the default re-solves (SQP, IPOPT where SQP fails), IPOPT only and SQP only;
- one plan step, two fingers (prototype, task d's motion, ecoflex-00-30), closed form and
  CasADi warm (the problem built once and reused): the time of a plan of 2k steps minus that of
  k steps, over k (the set-up each plan pays once cancels), median of ``--repeat`` interleaved
  pairs: ``plan_step_closed_form_us`` (solve + FK + β + equilibrium + record) and
  ``plan_step_casadi_us``;
- baseline in the same process: one Pinocchio forward-kinematics pass per planned step and
  finger (what merely *checking* the plans costs), so the ratio holds on a noisy machine;
- the CasADi figures again with IPOPT alone (``StepProblem(newton=False)``, the step before
  Newton's method took the square steps: :mod:`graspopt.solvers.nlp.newton`), in the same
  run: ``tasks_casadi_ipopt_s``, ``plan_step_casadi_ipopt_us``. CPU times (of the thread) are
  printed beside the wall times (``*_cpu_s``, ``*_cpu_us``): the machine is shared.

The compiled step (:mod:`graspopt.planning.step_kernel`, numba): a fresh interpreter's
compilation of its kernel (``step_kernel_first_call_cold_s``, the cache emptied first into a
temporary ``NUMBA_CACHE_DIR`` of the child only) or its cache load (``step_kernel_first_call_s``),
numba's import (``numba_import_s``) timed apart, before it.

``--old REV``: the closed-form and the CasADi plan step of the package at git revision REV
(``studies/old_code.py``) and of this one, interleaved in this process, CPU time of the thread
(the step as above), medians: ``old_plan_step_closed_form_us`` / ``new_plan_step_closed_form_us``,
``old_plan_step_casadi_us`` / ``new_plan_step_casadi_us``.

The shares of a step that are not the planner's own, CPU time of the thread at the step's
configuration, same run: ``step_fk_us`` (the one forward-kinematics pass and the two contact
frames, :func:`graspopt.contact.fingertips.columns_at`) and ``step_equilibrium_us`` (the 16-line
test of the pair from those frames, ``PairAfterFK``).

Goals (issue 5 §5): all tasks <= 1 s with the closed form, <= 5 s with CasADi; one boundary
<= 20 ms. Issue 12: a closed-form step <= 50 µs, a CasADi step <= 0.3 ms, the tasks with CasADi
<= 0.6 s.

    python studies/bench_plan.py [--repeat 3] [--json]
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from importlib import import_module

import numpy as np
import pinocchio as pin

from graspopt.contact.materials import materials, resolve_contact
from graspopt.model.hand import load_hand
from graspopt.model.objects import Displacement
from graspopt.planning.continuation import _Tracker, continuation_boundary
from graspopt.planning.planner import plan
from graspopt.planning.start import initial_grasp
from graspopt.planning.tasks import PAPER_OBJECTS, TASKS, run_task


def _plan_all(hand, grasps, solver: str) -> tuple[float, int, bool, float]:  # noqa: ANN001
    """(wall time [s], steps, all ok, CPU time of the thread [s]) of the 24 tasks."""
    names = [m.name for m in materials()][:3]
    t0, c0 = time.perf_counter(), time.thread_time()
    results = [
        run_task(hand, t, o, m, solver=solver, grasp=grasps[o]) for t in TASKS for o in PAPER_OBJECTS for m in names
    ]
    elapsed, cpu = time.perf_counter() - t0, time.thread_time() - c0
    return elapsed, sum(len(r.plan.steps) for r in results), all(r.plan.ok for r in results), cpu


#: The problem cache's idle problems built with ``newton=False``, kept between uses of ipopt_alone.
_IPOPT_IDLE: dict = {}


@contextlib.contextmanager
def ipopt_alone() -> Iterator[None]:
    """The planner's CasADi steps by IPOPT alone (``newton=False``), for the old figures.

    Swaps the class the problem cache builds, and its idle problems for those built before
    with ``newton=False`` (so that each kind is reused as in a process that plans many tasks,
    and none is lent to the other): a study's device, not an API.
    """
    from graspopt.solvers.nlp import cache

    built = cache.StepProblem
    mine = dict(cache._IDLE)  # noqa: SLF001
    cache._IDLE.clear()  # noqa: SLF001
    cache._IDLE.update(_IPOPT_IDLE)  # noqa: SLF001
    cache.StepProblem = functools.partial(built, newton=False)
    try:
        yield
    finally:
        cache.StepProblem = built
        _IPOPT_IDLE.clear()
        _IPOPT_IDLE.update(cache._IDLE)  # noqa: SLF001
        cache._IDLE.clear()  # noqa: SLF001
        cache._IDLE.update(mine)  # noqa: SLF001


def plan_step_us(hand, grasp, solver: str, k: int, repeat: int) -> tuple[float, float]:  # noqa: ANN001
    """µs per step (wall, CPU of the thread): (plan of 2k steps − plan of k steps) / k, medians of pairs."""
    motion = Displacement(translation=(0.0, 0.0, 0.010), rotation_vector=(0.0, 0.26, 0.0))  # task d
    plan(hand, grasp, motion, "ecoflex-00-30", solver=solver, steps=k)  # warm: imports, the NLP built
    wall, cpu = [], []
    for _ in range(repeat):
        times = []
        for n in (2 * k, k):
            t0, c0 = time.perf_counter(), time.thread_time()
            p = plan(hand, grasp, motion, "ecoflex-00-30", solver=solver, steps=n)
            times.append((time.perf_counter() - t0, time.thread_time() - c0))
            assert p.ok, p.reason
        wall.append((times[0][0] - times[1][0]) / k)
        cpu.append((times[0][1] - times[1][1]) / k)
    return 1e6 * statistics.median(wall), 1e6 * statistics.median(cpu)


def old_and_new_step_us(rev: str, k: int, repeat: int) -> dict:
    """The plan steps [µs of thread CPU time] of the package at ``rev`` and of this one, interleaved."""
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import old_code

    import graspopt

    figures = {}
    for tag, pkg in (("old", old_code.load(rev)), ("new", graspopt)):
        go = import_module(pkg.__name__)
        planner = import_module(pkg.__name__ + ".planning.planner")
        hand = go.load_hand("prototype")
        grasp = go.initial_grasp(hand, go.Sphere())
        motion = go.Displacement(translation=(0.0, 0.0, 0.010), rotation_vector=(0.0, 0.26, 0.0))  # task d

        for solver in ("closed-form", "casadi"):

            def step(planner=planner, hand=hand, grasp=grasp, motion=motion, solver=solver) -> float:  # noqa: ANN001
                spent = []
                for n in (2 * k, k):
                    t0 = time.thread_time()
                    planner.plan(hand, grasp, motion, "ecoflex-00-30", solver=solver, steps=n)
                    spent.append(time.thread_time() - t0)
                return (spent[0] - spent[1]) / k * 1e6

            figures[f"{tag}_plan_step_{solver.replace('-', '_')}_us"] = step
    out = old_code.interleaved(figures, repeat)
    out["old_over_new"] = out["old_plan_step_closed_form_us"] / out["new_plan_step_closed_form_us"]
    out["old_over_new_casadi"] = out["old_plan_step_casadi_us"] / out["new_plan_step_casadi_us"]
    out["old_rev"] = rev
    return out


_FIRST_STEP = """
import time
t0 = time.perf_counter()
import numba
t1 = time.perf_counter()
from graspopt.planning import step_kernel
t2 = time.perf_counter()
step_kernel.KERNEL.get()
print(t1 - t0, time.perf_counter() - t2)
"""


def first_step_s(cold: bool) -> tuple[float, float]:
    """(numba's import, the step kernel's compile or cache load) in a fresh interpreter [s, wall]."""
    env = dict(os.environ)
    with tempfile.TemporaryDirectory() as cache:
        if cold:  # the child's cache only: an empty directory of its own
            env["NUMBA_CACHE_DIR"] = cache
        done = subprocess.run([sys.executable, "-c", _FIRST_STEP], capture_output=True, text=True, env=env, check=True)
    numba_s, kernel_s = (float(v) for v in done.stdout.split()[-2:])
    return numba_s, kernel_s


def step_shares_us(hand, grasp, n: int = 2000, repeat: int = 5) -> dict[str, float]:  # noqa: ANN001
    """Parts of one step at the start [µs of thread CPU time, medians]: the reference path's and the compiled one's.

    ``step_fk_us``: the reference path's FK pass and two contact frames; ``step_equilibrium_us``:
    its 16-line test of the pair from them (PairAfterFK); ``step_kernel_us``: the compiled step's
    kernel call alone (closed form, FK, β, domain, 16 lines); ``step_compiled_us``: the compiled
    step with its targets and record (:meth:`CompiledSteps.step`).
    """
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from old_code import thread_us

    from graspopt.contact.equilibrium import PairAfterFK
    from graspopt.contact.fingertips import columns_at
    from graspopt.planning.domain import analytic_domain
    from graspopt.planning.planner import PlanStep
    from graspopt.planning.step_kernel import O_TARGETS, CompiledSteps
    from graspopt.planning.stepping import PlanSteps

    contact = resolve_contact("ecoflex-00-30")
    pair = PairAfterFK(hand, contact, grasp.fingers)
    q = grasp.q
    frames = columns_at(hand, q, grasp.fingers)
    motion = Displacement(translation=(0.0, 0.0, 0.010), rotation_vector=(0.0, 0.26, 0.0))  # task d
    domains = {f: analytic_domain(hand, grasp, contact, f) for f in grasp.fingers}
    steps = CompiledSteps(PlanSteps(hand, grasp, motion, domains, True), contact, PlanStep, True)
    out = np.empty(steps.size)
    rotation = steps.kit.rotation_at(0.01)
    out[O_TARGETS : O_TARGETS + 3], out[O_TARGETS + 3 : O_TARGETS + 6] = (rotation.dot(r) for r in steps.relative)
    parts = {
        "step_fk_us": lambda: columns_at(hand, q, grasp.fingers),
        "step_equilibrium_us": lambda: pair(frames),
        "step_kernel_us": lambda: steps.kernel(steps.k, steps.tape, q, 0.01, True, out),
        "step_compiled_us": lambda: steps.step(1, 0.01, q),
    }
    return {k: statistics.median(thread_us(fn, n) for _ in range(repeat)) for k, fn in parts.items()}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="repetitions; the best is reported")
    parser.add_argument("--boundaries", type=int, default=5, help="continuation boundaries timed per solver")
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--old", metavar="REV", default=None, help="also time the step of the package at git REV")
    parser.add_argument(
        "--first-call",
        choices=("both", "warm", "none"),
        default="both",
        help="the step kernel in a fresh interpreter: cold cache (compile) and warm (cache load), warm only, or none",
    )
    args = parser.parse_args(argv)

    hand = load_hand("prototype")
    grasps = {o: initial_grasp(hand, obj) for o, obj in PAPER_OBJECTS.items()}
    cf = [_plan_all(hand, grasps, "closed-form") for _ in range(args.repeat)]
    nl, old = [], []
    for _ in range(max(1, args.repeat - 1)):  # interleaved: new, then IPOPT alone
        nl.append(_plan_all(hand, grasps, "casadi"))
        with ipopt_alone():
            old.append(_plan_all(hand, grasps, "casadi"))
    steps = cf[0][1]
    step_cf_us, step_cf_cpu = plan_step_us(hand, grasps["sphere"], "closed-form", 100, 2 * args.repeat + 1)
    step_nl_us, step_nl_cpu = plan_step_us(hand, grasps["sphere"], "casadi", 100, 2 * args.repeat + 1)
    with ipopt_alone():
        step_old_us, step_old_cpu = plan_step_us(hand, grasps["sphere"], "casadi", 20, args.repeat + 1)
    shares = step_shares_us(hand, grasps["sphere"])

    # Baseline: one Pinocchio FK pass per planned step (both fingers), same process.
    data = hand.model.createData()
    q = grasps["sphere"].q
    t0 = time.perf_counter()
    for _ in range(steps):
        pin.framesForwardKinematics(hand.model, data, q)
    fk_s = time.perf_counter() - t0

    boundary_ms = {}
    boundary_angle = {}
    contact = resolve_contact("ecoflex-00-30")
    for solver in ("auto", "ipopt", "sqp"):
        tracker = _Tracker(hand, grasps["sphere"], contact, "A", "B", solver)
        times = []
        for _ in range(args.boundaries):
            t0 = time.perf_counter()
            b = continuation_boundary(tracker, 1, lambda holding: bool(holding.any()))
            times.append(time.perf_counter() - t0)
        boundary_ms[solver] = 1e3 * statistics.median(times)
        boundary_angle[solver] = b.angle

    summary = {
        "tasks_closed_form_s": min(r[0] for r in cf),
        "tasks_casadi_s": min(r[0] for r in nl),
        "tasks_casadi_cpu_s": min(r[3] for r in nl),
        "tasks_casadi_ipopt_s": min(r[0] for r in old),
        "tasks_casadi_ipopt_cpu_s": min(r[3] for r in old),
        "tasks_all_ok_closed_form": all(r[2] for r in cf),
        "tasks_all_ok_casadi": all(r[2] for r in nl) and all(r[2] for r in old),
        "planned_steps": steps,
        "plan_step_closed_form_us": step_cf_us,
        "plan_step_casadi_us": step_nl_us,
        "plan_step_casadi_ipopt_us": step_old_us,
        "plan_step_closed_form_cpu_us": step_cf_cpu,
        "plan_step_casadi_cpu_us": step_nl_cpu,
        "plan_step_casadi_ipopt_cpu_us": step_old_cpu,
        **shares,
        "baseline_fk_per_step_s": fk_s,
        "continuation_boundary_ms": boundary_ms["auto"],
        "continuation_boundary_ms_auto": boundary_ms["auto"],
        "continuation_boundary_ms_ipopt": boundary_ms["ipopt"],
        "continuation_boundary_ms_sqp": boundary_ms["sqp"],
        "boundary_deg": {k: v * 180 / 3.141592653589793 for k, v in boundary_angle.items()},
    }
    print(
        f"24 paper tasks ({steps} steps): closed form {summary['tasks_closed_form_s']:.3f} s (goal <= 1 s), "
        f"CasADi {summary['tasks_casadi_s']:.3f} s wall, {summary['tasks_casadi_cpu_s']:.3f} s CPU "
        f"(goal <= 0.6 s; IPOPT alone {summary['tasks_casadi_ipopt_s']:.3f} s wall, "
        f"{summary['tasks_casadi_ipopt_cpu_s']:.3f} s CPU)"
    )
    print(
        f"one plan step, two fingers (wall / CPU): closed form {step_cf_us:.1f} / {step_cf_cpu:.1f} us (goal <= 50 "
        f"us), CasADi warm {step_nl_us:.1f} / {step_nl_cpu:.1f} us (goal <= 300 us; IPOPT alone {step_old_us:.1f} / "
        f"{step_old_cpu:.1f} us)"
    )
    print(
        f"of one step, CPU: the compiled step {shares['step_compiled_us']:.2f} us, of which its kernel call "
        f"{shares['step_kernel_us']:.2f} us; the reference path's FK pass and two contact frames "
        f"{shares['step_fk_us']:.1f} us, its 16-line test from them {shares['step_equilibrium_us']:.1f} us"
    )
    print(
        f"baseline: one Pinocchio FK pass per step = {fk_s * 1e3:.2f} ms "
        f"(closed form / baseline = {summary['tasks_closed_form_s'] / fk_s:.0f}x)"
    )
    print(
        f"one continuation boundary at 0.01 deg: default (SQP, IPOPT fallback) {boundary_ms['auto']:.1f} ms "
        f"(goal <= 20 ms); IPOPT only {boundary_ms['ipopt']:.1f} ms, SQP only {boundary_ms['sqp']:.1f} ms"
    )
    if args.first_call != "none":
        if args.first_call == "both":
            _, summary["step_kernel_first_call_cold_s"] = first_step_s(cold=True)
        summary["numba_import_s"], summary["step_kernel_first_call_s"] = first_step_s(cold=False)
        cold = summary.get("step_kernel_first_call_cold_s")
        print(
            "the compiled step's kernel in a fresh interpreter (wall): "
            + (f"cold cache (compile) {cold:.2f} s, " if cold is not None else "")
            + f"warm cache (load) {summary['step_kernel_first_call_s']:.2f} s, after numba's import "
            f"{summary['numba_import_s']:.2f} s"
        )
    if args.old:
        summary["old_and_new"] = ab = old_and_new_step_us(args.old, 100, 2 * args.repeat + 1)
        print(
            f"closed-form plan step, old ({args.old}) against new, same process, thread CPU time: "
            f"old {ab['old_plan_step_closed_form_us']:.1f} us, new {ab['new_plan_step_closed_form_us']:.1f} us "
            f"({ab['old_over_new']:.2f}x)"
        )
        print(
            f"CasADi plan step, old ({args.old}) against new, same process, thread CPU time: "
            f"old {ab['old_plan_step_casadi_us']:.1f} us, new {ab['new_plan_step_casadi_us']:.1f} us "
            f"({ab['old_over_new_casadi']:.2f}x)"
        )
    if args.json:
        print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
