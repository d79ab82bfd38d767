"""Benchmark: solve time per finger-step of the step NLP, IPOPT and SQP, warm and cold (issue 4 §5).

The steps: trajectories of the prototype's paper start (70 mm sphere, Dragon Skin 30) split
into the planner's 1 mm / 1° steps — the paper's four tasks (Fig. 10) first, then seeded
random displacements (translation up to 10 mm, rotation up to 10° about a random axis) until
``--n`` trajectories. Each trajectory's steps are first solved once by SQP warm-started along
it; those answers are the previous configurations every method starts each step from, so all
methods solve the same steps. Methods, each step timed ``--repeat`` times and the fastest
kept (the machine is shared):

- ``sqp warm`` / ``ipopt warm``: :class:`graspopt.solvers.nlp.StepProblem` (both fingers in one
  problem) solved along the trajectory: x0 = the previous step's answer and, for SQP, its
  multipliers;
- ``sqp cold`` / ``ipopt cold``: the same steps from x0 = the trajectory's start (the
  initial grasp) with no multipliers — what a solve without the previous answer costs;
- ``ipopt`` is IPOPT alone (``newton=False``, the step before Newton's method); ``newton
  warm`` / ``newton cold``: the default IPOPT problem, whose square steps Newton's method takes
  (:mod:`graspopt.solvers.nlp.newton`; IPOPT where it declines);
- ``closed form``: :func:`graspopt.model.grasp.distal_angle_keeping_beta` + :func:`closed_form`
  per finger, nearest the previous configuration;
- ``iterative IK``: damped least squares on Pinocchio's frame Jacobians, per finger, on the
  same 4 equations (contact position + β), from the previous configuration to 1e-12.

Times per finger-step: an NLP solve of the two fingers counts as two finger-steps (its time
halved); the closed form and the IK run per finger. "solver" times are the solver call
(``StepResult.solve_time``); "call" times include graspopt's input checks and report.
Each method's answers are also compared with the closed form's (the exact optimum of these
paper-structured fingers): ``max |dq| vs closed form``. Goal: SQP warm median <= 0.3 ms per
finger-step. On a shared machine the figures move by
±50 % with its load; the ratios to the closed form, timed in the same run, move less.

    python studies/bench_nlp.py [--n 12] [--repeat 3] [--seed 0] [--json]
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time

import numpy as np
import pinocchio as pin

from graspopt.contact.materials import resolve_contact
from graspopt.model.grasp import distal_angle_keeping_beta
from graspopt.model.hand import load_hand
from graspopt.model.objects import Displacement, Sphere
from graspopt.model.structure import joint_axis
from graspopt.planning.planner import default_steps
from graspopt.planning.start import initial_grasp
from graspopt.planning.tasks import TASKS
from graspopt.solvers.closed_form import closed_form
from graspopt.solvers.nlp import StepProblem

GOAL_SQP_WARM_MS = 0.3  # issue 4 §5 (TRAC-IK reports 0.38 ms mean per solve on a 7-DOF arm)


def trajectories(n: int, seed: int) -> list[Displacement]:
    """The paper's tasks, then seeded random displacements, ``n`` in all."""
    out = [t.displacement for t in TASKS.values()][:n]
    rng = np.random.default_rng(seed)
    while len(out) < n:
        t = rng.standard_normal(3)
        t *= 0.010 * rng.uniform() / np.linalg.norm(t)  # up to 10 mm
        axis = rng.standard_normal(3)
        out.append(
            Displacement(
                translation=t, rotation_vector=axis / np.linalg.norm(axis) * math.radians(10.0) * rng.uniform()
            )
        )
    return out


def steps_of(grasp, displacement: Displacement):  # noqa: ANN001, ANN201
    """(targets, com) of each planner step (targets follow the object from the initial grasp)."""
    k = default_steps(displacement)
    out = []
    for i in range(1, k + 1):
        d = displacement.fraction(i / k)
        out.append(({f: d.apply(grasp.contacts[f], grasp.com) for f in grasp.fingers}, grasp.com + d.translation))
    return out


class DlsIk:
    """Damped least squares on one finger's contact position and β, Pinocchio Jacobians.

    Task error ``e = [(c − target) / L; wrap(β − β1)]`` (L = 0.1 m makes the position rows
    radian-like), exact Jacobian of β from the frame's linear and angular Jacobians (the
    distal direction d and pad normal n turn with the distal link), step
    ``Δq = Jᵀ (J Jᵀ + μ² I)⁻¹ (−e)`` with μ = 1e-6, until |e| < 1e-12 (max 50 iterations).
    """

    L = 0.1  # [m], position scale
    MU = 1e-6  # damping

    def __init__(self, hand, finger: str) -> None:  # noqa: ANN001
        self.model = hand.model
        self.data = hand.model.createData()
        f = hand.finger(finger)
        self.fid = f.contact_frame_id
        self.jl = f.joint_ids[-1]
        self.axis = joint_axis(hand.model, self.jl)
        self.idx = list(f.q_indices)
        self.lower, self.upper = hand.lower[self.idx], hand.upper[self.idx]

    def solve(self, q0: np.ndarray, target: np.ndarray, com: np.ndarray, beta1: float) -> tuple[np.ndarray, int]:
        q = q0.copy()
        m, d_ = self.model, self.data
        for it in range(50):
            pin.forwardKinematics(m, d_, q)
            pin.updateFramePlacement(m, d_, self.fid)
            c = d_.oMf[self.fid].translation
            dv = c - d_.oMi[self.jl].translation
            d = dv / np.linalg.norm(dv)
            n = np.cross(d_.oMi[self.jl].rotation @ self.axis, d)
            n /= np.linalg.norm(n)
            u = com - c
            x, y = float(d @ u), -float(n @ u)
            e = np.empty(4)
            e[:3] = (c - target) / self.L
            e[3] = math.remainder(math.atan2(y, x) - beta1, 2 * math.pi)
            if float(np.abs(e).max()) < 1e-12:
                return q, it
            J6 = pin.computeFrameJacobian(m, d_, q, self.fid, pin.LOCAL_WORLD_ALIGNED)[:, self.idx]
            jv, jw = J6[:3], J6[3:]
            jb = (x * (-(np.cross(n, u) @ jw) + n @ jv) - y * (np.cross(d, u) @ jw - d @ jv)) / (x * x + y * y)
            J = np.vstack([jv / self.L, jb])
            dq = J.T @ np.linalg.solve(J @ J.T + self.MU**2 * np.eye(4), -e)
            q[self.idx] = np.clip(q[self.idx] + dq, self.lower, self.upper)
        return q, 50


def _stats(times_s: list[float], scale: float) -> dict[str, float]:
    a = np.asarray(times_s) * scale
    return {"median": float(np.median(a)), "p95": float(np.percentile(a, 95)), "max": float(a.max())}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=12, help="trajectories (the 4 paper tasks first), default 12")
    parser.add_argument("--repeat", type=int, default=3, help="times each step is timed; the fastest is kept")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", action="store_true", help="print the figures as JSON on the last line")
    args = parser.parse_args(argv)
    if args.n < 1 or args.repeat < 1:
        parser.error("--n and --repeat must be >= 1")

    hand = load_hand("prototype")
    contact = resolve_contact("dragon-skin-30")
    grasp = initial_grasp(hand, Sphere(diameter=0.070))
    fingers = grasp.fingers
    nf = len(fingers)
    problems = {
        "sqp": StepProblem(hand, grasp, contact, solver="sqp"),
        "ipopt": StepProblem(hand, grasp, contact, solver="ipopt", newton=False),
        "newton": StepProblem(hand, grasp, contact, solver="ipopt"),
    }
    iks = {f: DlsIk(hand, f) for f in fingers}

    trajs = [steps_of(grasp, d) for d in trajectories(args.n, args.seed)]
    # Reference answers: SQP warm-started along each trajectory.
    refs = []
    for steps in trajs:
        q = grasp.q.copy()
        problems["sqp"].reset()
        seq = []
        for targets, com in steps:
            r = problems["sqp"].solve(targets, com, q).raise_for_status()
            seq.append(q)
            q = r.q
        refs.append((seq, q))
    n_steps = sum(len(s) for s in trajs)
    # The closed form's answer of each step (both fingers), nearest its previous configuration.
    exact = []
    for steps, (seq, _) in zip(trajs, refs, strict=True):
        for (targets, com), q_prev in zip(steps, seq, strict=True):
            q = q_prev.copy()
            for f in fingers:
                omega = distal_angle_keeping_beta(hand, f, targets[f], com, grasp.betas[f])
                q = closed_form(hand, f, targets[f], omega, q_near=q_prev).solution.apply(hand, q)
            exact.append(q)

    solver_t: dict[str, list[float]] = {}
    call_t: dict[str, list[float]] = {}
    max_diff: dict[str, float] = {}
    exact_diff: dict[str, float] = {}
    fails: dict[str, int] = {}
    for name in ("sqp", "ipopt", "newton"):
        p = problems[name]
        for mode in ("warm", "cold"):
            key = f"{name}_{mode}"
            best_solver = [math.inf] * n_steps
            best_call = [math.inf] * n_steps
            diff, bad = 0.0, 0
            for _ in range(args.repeat):
                k = 0
                for steps, (seq, _) in zip(trajs, refs, strict=True):
                    p.reset()
                    for (targets, com), q_prev in zip(steps, seq, strict=True):
                        x0 = None if mode == "warm" else grasp.q
                        if mode == "cold":
                            p.reset()
                        t0 = time.perf_counter()
                        r = p.solve(targets, com, q_prev, x0=x0, warm_start=mode == "warm")
                        t1 = time.perf_counter()
                        best_solver[k] = min(best_solver[k], r.solve_time)
                        best_call[k] = min(best_call[k], t1 - t0)
                        bad += not r.success
                        k += 1
            # agreement with the reference answers and the closed form (last repetition)
            k, dex = 0, 0.0
            for steps, (seq, q_end) in zip(trajs, refs, strict=True):
                answers = seq[1:] + [q_end]
                for (targets, com), q_prev, q_ref in zip(steps, seq, answers, strict=True):
                    r = p.solve(targets, com, q_prev, x0=None if mode == "warm" else grasp.q)
                    diff = max(diff, float(np.max(np.abs(r.q - q_ref))))
                    dex = max(dex, float(np.max(np.abs(r.q - exact[k]))))
                    k += 1
            exact_diff[key] = dex
            solver_t[key] = [t / nf for t in best_solver]
            call_t[key] = [t / nf for t in best_call]
            max_diff[key] = diff
            fails[key] = bad // args.repeat

    # Closed form and iterative IK, per finger, on the same steps.
    cf_t, ik_t, ik_iter = [], [], []
    cf_diff = ik_diff = 0.0
    for steps, (seq, q_end) in zip(trajs, refs, strict=True):
        answers = seq[1:] + [q_end]
        for (targets, com), q_prev, q_ref in zip(steps, seq, answers, strict=True):
            for f in fingers:
                idx = list(hand.finger(f).q_indices)
                best = math.inf
                for _ in range(args.repeat):
                    t0 = time.perf_counter()
                    omega = distal_angle_keeping_beta(hand, f, targets[f], com, grasp.betas[f])
                    sol = closed_form(hand, f, targets[f], omega, q_near=q_prev).solution
                    best = min(best, time.perf_counter() - t0)
                cf_t.append(best)
                cf_diff = max(cf_diff, float(np.max(np.abs(sol.q - q_ref[idx]))))
                best = math.inf
                for _ in range(args.repeat):
                    t0 = time.perf_counter()
                    q_ik, it = iks[f].solve(q_prev, targets[f], com, grasp.betas[f])
                    best = min(best, time.perf_counter() - t0)
                ik_t.append(best)
                ik_iter.append(it)
                ik_diff = max(ik_diff, float(np.max(np.abs(q_ik[idx] - q_ref[idx]))))

    ms = {k: _stats(v, 1e3) for k, v in solver_t.items()}
    ms_call = {k: _stats(v, 1e3) for k, v in call_t.items()}
    cf = _stats(cf_t, 1e3)
    ik = _stats(ik_t, 1e3)
    print(
        f"{len(trajs)} trajectories, {n_steps} steps x {nf} fingers = {n_steps * nf} finger-steps; "
        f"fastest of {args.repeat} per step"
    )
    print("| method | median [ms] | p95 [ms] | call median [ms] | / closed form | max |dq| vs ref [rad] | failures |")
    print("|---|---|---|---|---|---|---|")
    for key in ("sqp_warm", "sqp_cold", "ipopt_warm", "ipopt_cold", "newton_warm", "newton_cold"):
        print(
            f"| {key.replace('_', ' ')} | {ms[key]['median']:.4f} | {ms[key]['p95']:.4f} | "
            f"{ms_call[key]['median']:.4f} | {ms[key]['median'] / cf['median']:.1f}x | {max_diff[key]:.1e} | "
            f"{fails[key]} |"
        )
    print(f"| closed form | {cf['median']:.4f} | {cf['p95']:.4f} | - | 1.0x | {cf_diff:.1e} | 0 |")
    print(
        f"| iterative IK (DLS) | {ik['median']:.4f} | {ik['p95']:.4f} | - | {ik['median'] / cf['median']:.1f}x | "
        f"{ik_diff:.1e} | - |"
    )
    print(
        "max |dq| vs closed form [rad]: "
        + ", ".join(f"{k.replace('_', ' ')} {v:.1e}" for k, v in exact_diff.items())
        + f"; newton warm / ipopt warm (solver time) = {ms['newton_warm']['median'] / ms['ipopt_warm']['median']:.3f}"
    )
    goal = ms["sqp_warm"]["median"] <= GOAL_SQP_WARM_MS
    print(
        f"SQP warm median {ms['sqp_warm']['median']:.4f} ms per finger-step (goal <= {GOAL_SQP_WARM_MS} ms: "
        f"{'met' if goal else 'NOT met'}); iterative IK median {statistics.median(ik_iter):.0f} iterations"
    )
    if args.json:
        summary = {
            "sqp_warm_median_ms": ms["sqp_warm"]["median"],
            "sqp_warm_p95_ms": ms["sqp_warm"]["p95"],
            "sqp_cold_median_ms": ms["sqp_cold"]["median"],
            "sqp_cold_p95_ms": ms["sqp_cold"]["p95"],
            "ipopt_warm_median_ms": ms["ipopt_warm"]["median"],
            "ipopt_warm_p95_ms": ms["ipopt_warm"]["p95"],
            "ipopt_cold_median_ms": ms["ipopt_cold"]["median"],
            "ipopt_cold_p95_ms": ms["ipopt_cold"]["p95"],
            "newton_warm_median_ms": ms["newton_warm"]["median"],
            "newton_warm_p95_ms": ms["newton_warm"]["p95"],
            "newton_cold_median_ms": ms["newton_cold"]["median"],
            "sqp_warm_call_median_ms": ms_call["sqp_warm"]["median"],
            "ipopt_warm_call_median_ms": ms_call["ipopt_warm"]["median"],
            "newton_warm_call_median_ms": ms_call["newton_warm"]["median"],
            "max_joint_diff_to_closed_form_rad": exact_diff,
            "closed_form_us": 1e3 * cf["median"],
            "closed_form_p95_us": 1e3 * cf["p95"],
            "iterative_ik_ms": ik["median"],
            "iterative_ik_p95_ms": ik["p95"],
            "ratio_sqp_warm_to_closed_form": ms["sqp_warm"]["median"] / cf["median"],
            "ratio_ipopt_warm_to_closed_form": ms["ipopt_warm"]["median"] / cf["median"],
            "ratio_iterative_ik_to_closed_form": ik["median"] / cf["median"],
            "ratio_sqp_warm_to_iterative_ik": ms["sqp_warm"]["median"] / ik["median"],
            "max_joint_diff_rad": max([*max_diff.values(), cf_diff, ik_diff]),
            "failures": fails,
            "finger_steps": n_steps * nf,
            "goal_sqp_warm_met": goal,
        }
        print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
