"""Figure 10 and Table III: the paper's four manipulation tasks, planned on the prototype.

For each task (a)-(d), object (70 mm sphere, 70 mm cube) and fingertip material, plan the
motion from the paper's start, draw it like Fig. 10 and tabulate target, planned (recovered by
FK of the planned joints) and the equilibrium margin at the end, beside the paper's Table III
experimental row. The planned motion must meet the target to 1e-9 m and 1e-9 rad.

    python studies/fig10_tasks.py --out out/fig10 [--solver closed-form|casadi] [--json]
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np

from graspopt.contact.materials import materials
from graspopt.interface.progress import progress_bar
from graspopt.interface.report import task_rows, task_table
from graspopt.model.hand import load_hand
from graspopt.planning.tasks import TASKS, run_task


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/fig10", help="folder for the figures, CSV and markdown table")
    parser.add_argument("--solver", default="auto", choices=("auto", "closed-form", "casadi"))
    parser.add_argument("--task", nargs="+", default=list(TASKS))
    parser.add_argument("--object", nargs="+", default=["sphere", "cube"])
    parser.add_argument("--material", nargs="+", default=[m.name for m in materials()])
    parser.add_argument("--no-plots", action="store_true", help="skip the figures")
    parser.add_argument("--json", action="store_true", help="print a JSON summary on the last line")
    args = parser.parse_args(argv)

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    hand = load_hand("prototype")
    combos = [(t, o, m) for t in args.task for o in args.object for m in args.material]
    tick = progress_bar(len(combos), "tasks", enabled=not args.json)
    results = []
    for t, o, m in combos:
        results.append(run_task(hand, t, o, m, solver=args.solver))
        tick()
    rows = task_rows(results)
    if not args.no_plots:
        from graspopt.interface.outputs import save_figure
        from graspopt.interface.plots import plot_task, task_figure_name

        for r in results:
            save_figure(plot_task(r).figure, out / task_figure_name(r))
    text = task_table(rows)
    (out / "table3.md").write_text(text + "\n")
    with open(out / "table3.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            [
                "task",
                "object",
                "material",
                "status",
                "t_cmd_x_m",
                "t_cmd_z_m",
                "r_cmd_y_rad",
                "t_plan_x_m",
                "t_plan_z_m",
                "r_plan_y_rad",
                "max_contact_error_m",
                "max_beta_error_rad",
                "holds_throughout",
                "final_margin_rad",
                "seconds",
            ]
        )
        for r in rows:
            c, p = r["commanded"], r["planned"] or {"translation": [np.nan] * 3, "rotation_vector": [np.nan] * 3}
            w.writerow(
                [
                    r["task"],
                    r["object"],
                    r["material"],
                    r["status"],
                    c["translation"][0],
                    c["translation"][2],
                    c["rotation_vector"][1],
                    p["translation"][0],
                    p["translation"][2],
                    p["rotation_vector"][1],
                    r["max_contact_error"],
                    r["max_beta_error"],
                    r["holds_throughout"],
                    r["final_margin"],
                    r["seconds"],
                ]
            )
    errors_t = [
        np.max(np.abs(np.subtract(r["planned"]["translation"], r["commanded"]["translation"])))
        for r in rows
        if r["planned"]
    ]
    errors_r = [
        np.max(np.abs(np.subtract(r["planned"]["rotation_vector"], r["commanded"]["rotation_vector"])))
        for r in rows
        if r["planned"]
    ]
    summary = {
        "n": len(rows),
        "ok": sum(r["status"] == "ok" for r in rows),
        "max_translation_error_m": float(max(errors_t, default=np.nan)),
        "max_rotation_error_rad": float(max(errors_r, default=np.nan)),
        "max_contact_error_m": float(max(r["max_contact_error"] for r in rows)),
        "max_beta_error_rad": float(max(r["max_beta_error"] for r in rows)),
        "all_hold": all(r["holds_throughout"] for r in rows),
        "out": str(out.resolve()),
    }
    print(text)
    print(
        f"\n{summary['ok']}/{summary['n']} plans ok; max error to target {summary['max_translation_error_m']:.2e} m, "
        f"{summary['max_rotation_error_rad']:.2e} rad; contacts {summary['max_contact_error_m']:.2e} m; "
        f"beta {summary['max_beta_error_rad']:.2e} rad; equilibrium held throughout: {summary['all_hold']}"
    )
    if args.json:
        print(json.dumps(summary))
    return 0 if summary["ok"] == summary["n"] else 1


if __name__ == "__main__":
    sys.exit(main())
