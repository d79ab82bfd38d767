"""Cross-validation: the redundancy-resolution NLP against the closed form (issue 4 §4).

Seeded random reachable steps (``graspopt.solvers.crossval.cross_validate``: random q within the
limits, a COM in front of the pad, a 1 mm / 1° displacement, ω from the fixed-β rule) on the
prototype's fingers A, B and the Allegro right hand's index, middle and ring fingers. For
each step the NLP optimum (position + fixed β) is compared with the closed-form branch
nearest the previous configuration. Writes to ``--out``:

- ``crossval.csv``: one row per step (inputs, both answers, status, residuals, times);
- ``crossval.md``: the summary table per hand and finger, then every disagreement with its
  inputs (nothing averaged away).

    python studies/crossval.py [--n 1000] [--seed 0] [--solver ipopt|sqp] [--out DIR] [--json]

``--json`` prints the summary as one JSON object on the last line: hand -> figures.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import time
from pathlib import Path

from graspopt.model.hand import load_hand
from graspopt.solvers.crossval import AGREEMENT_GOAL, CrossValidation, CrossValSummary, cross_validate
from graspopt.solvers.nlp import SOLVERS

HANDS = {"prototype": ("A", "B"), "allegro-right": ("index", "middle", "ring")}


def _row(label: str, s: CrossValSummary) -> str:
    return (
        f"| {label} | {s.n_steps} | {100 * s.success_rate_nlp:.2f} % | {100 * s.success_rate_closed_form:.2f} % "
        f"| {s.n_both} | {s.max_joint_diff_rad:.2e} | {s.median_joint_diff_rad:.2e} | {s.max_nlp_residual:.1e} "
        f"| {s.solve_time_median_ms:.3f} / {s.solve_time_p95_ms:.3f} / {s.solve_time_max_ms:.2f} "
        f"| {s.n_closed_form_only} / {s.n_nlp_only} / {s.n_different_branch} | {'yes' if s.goal_met else 'NO'} |"
    )


def _vec(v) -> str:  # noqa: ANN001
    return "(" + ", ".join(f"{x:.6f}" for x in v) + ")"


def markdown(results: dict[str, CrossValidation], solver: str, seed: int, n: int) -> str:
    """The summary table and the list of disagreements."""
    lines = [
        f"# NLP vs closed form — solver `{solver}`, seed {seed}, {n} steps per finger",
        "",
        f"Joint differences where both succeed (goal <= {AGREEMENT_GOAL:g} rad); residual: the NLP's largest",
        "constraint violation (m or rad); times of the NLP solve: median / p95 / max [ms]; disagreements:",
        "closed form only / NLP only / different branch.",
        "",
        "| hand:finger | steps | NLP ok | closed form ok | both | max diff [rad] | median diff [rad] | residual "
        "| NLP time [ms] | disagreements | goal |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for hand, cv in results.items():
        lines.append(_row(f"**{hand}**", cv.summary))
        for f, s in cv.per_finger.items():
            lines.append(_row(f"{hand}:{f}", s))
    lines += ["", "## Disagreements", ""]
    any_listed = False
    for hand, cv in results.items():
        for d in cv.disagreements:
            any_listed = True
            why = d.closed_form_error or (", ".join(d.nlp_violated) if d.nlp_violated else d.nlp_status)
            diff = "-" if d.joint_diff is None else f"{d.joint_diff:.3e} rad"
            lines.append(
                f"- {hand}:{d.finger} #{d.index} `{d.kind}`: q_prev {_vec(d.q_prev)} rad, target "
                f"{_vec(1e3 * d.target)} mm, com {_vec(1e3 * d.com)} mm, beta {d.beta:.6f} rad, omega "
                f"{d.omega:.6f} rad; closed form {_vec(d.closed_form_q)} rad (branch {d.closed_form_branch}, "
                f"jump {d.closed_form_move:.3f} rad); NLP {_vec(d.nlp_q)} rad ({d.nlp_status}, "
                f"{d.nlp_starts} starts; {why}); diff {diff}"
            )
    if not any_listed:
        lines.append("None.")
    return "\n".join(lines) + "\n"


def write_csv(path: Path, results: dict[str, CrossValidation]) -> None:
    """One row per sample."""
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            [
                "hand",
                "finger",
                "index",
                "kind",
                *(f"q_prev_{i}" for i in range(4)),
                "target_x",
                "target_y",
                "target_z",
                "com_x",
                "com_y",
                "com_z",
                "beta",
                "omega",
                "cf_ok",
                "cf_branch",
                *(f"cf_q_{i}" for i in range(4)),
                "cf_position_residual_m",
                "cf_beta_residual_rad",
                "nlp_ok",
                "nlp_status",
                *(f"nlp_q_{i}" for i in range(4)),
                "nlp_iterations",
                "nlp_starts",
                "nlp_time_ms",
                "nlp_max_residual",
                "joint_diff_rad",
            ]
        )
        for hand, cv in results.items():
            for s in cv.samples:
                w.writerow(
                    [
                        hand,
                        s.finger,
                        s.index,
                        s.kind,
                        *s.q_prev,
                        *s.target,
                        *s.com,
                        s.beta,
                        s.omega,
                        int(s.closed_form_ok),
                        s.closed_form_branch,
                        *s.closed_form_q,
                        s.closed_form_position_residual,
                        s.closed_form_beta_residual,
                        int(s.nlp_ok),
                        s.nlp_status,
                        *s.nlp_q,
                        s.nlp_iterations,
                        s.nlp_starts,
                        1e3 * s.nlp_time,
                        s.nlp_max_residual,
                        "" if s.joint_diff is None else s.joint_diff,
                    ]
                )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=1000, help="random steps per finger (default 1000)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--solver", choices=SOLVERS, default="ipopt")
    parser.add_argument("--hands", nargs="+", choices=sorted(HANDS), default=list(HANDS))
    parser.add_argument("--out", type=Path, default=Path("studies/out/crossval"), help="output folder")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON on the last line")
    args = parser.parse_args(argv)
    if args.n < 1:
        parser.error("--n must be >= 1")

    results: dict[str, CrossValidation] = {}
    t0 = time.perf_counter()
    for name in args.hands:
        hand = load_hand(name)
        results[name] = cross_validate(hand, HANDS[name], args.n, args.seed, solver=args.solver, label=name)
    elapsed = time.perf_counter() - t0

    args.out.mkdir(parents=True, exist_ok=True)
    write_csv(args.out / "crossval.csv", results)
    md = markdown(results, args.solver, args.seed, args.n)
    (args.out / "crossval.md").write_text(md)
    table = md.split("## Disagreements")[0]
    print(table.rstrip())
    n_dis = sum(cv.summary.n_disagreements for cv in results.values())
    print(f"\n{n_dis} disagreement(s) listed in {args.out / 'crossval.md'}; {elapsed:.1f} s")
    if args.json:
        summary = {name: cv.summary.as_dict() for name, cv in results.items()}
        for name, cv in results.items():
            summary[name]["per_finger"] = {f: s.as_dict() for f, s in cv.per_finger.items()}
            summary[name]["seconds"] = elapsed
        print(json.dumps(summary, allow_nan=False))
    return 0 if all(cv.summary.goal_met for cv in results.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
