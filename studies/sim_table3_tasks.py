"""Table III in MuJoCo: the four planned tasks of Fig. 10 executed on the simulated hand.

Each task (a: +20 mm along x, b: +15 mm along z, c: 15° about y, d: 15° about y and +10 mm
along z) is planned from the paper's start (graspopt.planning.tasks.run_task), then executed in
MuJoCo (graspopt.sim.run: squeeze, settle, follow the joint waypoints, hold) with the 70 mm
sphere and the 70 mm cube and each fingertip material. The achieved motion is the MuJoCo
object body's pose change from the settled grasp to the end, never our kinematics.

Writes ``sim_table3_tasks.csv`` (one row per task × object × material, SI units) and, for the
softest material, one picture per task and object (start | end) ``sim_task_<t>_<object>.png``;
prints the Table III comparison and checks the issue's goal (>= 95 % of every commanded
quantity for the softest material, no drop).

Then, as the paper did ("5 trials of sphere"), ``--trials`` (5) seeded trials per task, object
and material on perturbed models (graspopt.sim.perturb: a constant servo error N(0, σ²) per
joint, μ × U(0.9, 1.1) per pad, the COM U(±1 mm) per axis off the centre; the plan is the
unperturbed one), at each servo σ of ``--servo-std`` (0.5°, our estimate of the motors'
backlash, and 2° as a stress level). A trial **succeeds** when the object did not drop and the
full error (vector: the uncommanded motion included) is at most 20 % of the command, for the
translation and for the rotation. Reported: the success rate per material (the paper: "softer
fingertip[s] have higher successful rate"), and the achieved percentages (along the command)
with their spread. Writes ``sim_table3_trials.csv``.

    python studies/sim_table3_tasks.py [--out DIR] [--no-pictures] [--trials 5] [--servo-std 0.5 2] [--json]
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # headless offscreen rendering; before mujoco

from graspopt.contact.materials import materials
from graspopt.model.hand import load_hand
from graspopt.planning.tasks import PAPER_TABLE_III
from graspopt.sim.perturb import perturbed_task
from graspopt.sim.run import simulate_task, text_table
from graspopt.units import table

SOFTEST = "ecoflex-00-30"  # the lowest modulus of the three (graspopt.contact.materials)
GOAL_PERCENT = 95.0  # the goal for the softest material


def picture(result, path: Path) -> str:  # noqa: ANN001
    """Start | end picture of a simulated task; MuJoCo's renderer, else matplotlib."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from graspopt.sim.render import draw_state, render_state

    fig, axes = plt.subplots(1, 2, figsize=(9, 4))
    how = "MuJoCo offscreen render"
    try:
        images = [render_state(result.sim, s) for s in (result.start_state, result.end_state)]
        for ax, img in zip(axes, images, strict=True):
            ax.imshow(img)
            ax.set_axis_off()
    except Exception as exc:  # noqa: BLE001 - no GL context: draw the bodies instead
        how = f"matplotlib drawing (render failed: {type(exc).__name__})"
        for ax, state in zip(axes, (result.start_state, result.end_state), strict=True):
            draw_state(ax, result.sim, state)
    axes[0].set_title("start (settled grasp)")
    pct = [p for p in (result.translation_percent, result.rotation_percent) if p is not None]
    axes[1].set_title("end: " + ", ".join(f"{p:.1f} %" for p in pct) + (" DROPPED" if result.dropped else ""))
    fig.suptitle(f"task {result.task}, {result.object_name}, {result.material} (MuJoCo)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return how


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "out" / "sim")
    parser.add_argument("--no-pictures", action="store_true")
    parser.add_argument("--trials", type=int, default=5, help="seeded perturbed trials per task (0: none)")
    parser.add_argument("--servo-std", type=float, nargs="+", default=[0.5, 2.0], help="servo σ levels [deg]")
    parser.add_argument("--tasks", default="abcd", help="tasks of the trials (default abcd)")
    parser.add_argument("--json", action="store_true", help="print the trials' summary as JSON on the last line")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    hand = load_hand()
    names = [m.name for m in materials()]
    results = [simulate_task(t, o, m, hand=hand) for t in "abcd" for o in ("sphere", "cube") for m in names]
    rows = [r.to_json() for r in results]
    with open(args.out / "sim_table3_tasks.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            [
                "task",
                "object",
                "material",
                "commanded_translation_m",
                "commanded_rotation_rad",
                "achieved_translation_m",
                "achieved_rotation_rad",
                "translation_percent",
                "rotation_percent",
                "dropped",
                "grip_force_N",
                "squeeze_depth_m",
                "seconds",
            ]
        )
        for r in rows:
            w.writerow(
                [
                    r["task"],
                    r["object"],
                    r["material"],
                    r["commanded"]["translation"],
                    r["commanded"]["rotation_vector"],
                    r["achieved"]["translation"],
                    r["achieved"]["rotation_vector"],
                    r["achieved_percent"]["translation"],
                    r["achieved_percent"]["rotation"],
                    r["dropped"],
                    r["grip_force"],
                    r["squeeze_depth"],
                    r["seconds"],
                ]
            )
    print("Table III in MuJoCo: achieved / commanded, beside the paper's experiment (sphere, 5 trials)")
    print(text_table(rows))
    print()
    print("paper, Table III experiment:", {t: [(q, got) for q, _, got in v] for t, v in PAPER_TABLE_III.items()})
    if not args.no_pictures:
        for r in results:
            if r.material == SOFTEST:
                how = picture(r, args.out / f"sim_task_{r.task}_{r.object_name}.png")
        print(f"pictures ({how}) in {args.out}")
    soft = [r for r in results if r.material == SOFTEST]
    worst = min(p for r in soft for p in (r.translation_percent, r.rotation_percent) if p is not None)
    ok = all(not r.dropped for r in soft) and worst >= GOAL_PERCENT
    print(
        f"goal (>= {GOAL_PERCENT:g} % on every task, {SOFTEST}, no drop): {'met' if ok else 'NOT met'} "
        f"(worst {worst:.1f} %); {time.perf_counter() - t0:.1f} s"
    )
    if args.trials > 0:
        summary = trials(hand, names, args)
        summary["goal_met"] = ok
        if args.json:
            print(json.dumps(summary))
    return 0 if ok else 1


#: Largest full error, relative to the command, of a successful trial.
SUCCESS_ERROR = 0.20


def _success(r: dict) -> bool:
    if r["dropped"]:
        return False
    for key, norm in (("translation", "translation_norm"), ("rotation_vector", "rotation_angle")):
        cmd = math.sqrt(sum(v * v for v in r["commanded"][key]))
        if cmd > 0 and r["error"][norm] > SUCCESS_ERROR * cmd:
            return False
    return True


def _spread(values: list[float]) -> tuple[float, float]:
    n = len(values)
    mean = sum(values) / n
    return mean, math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1)) if n > 1 else 0.0


def trials(hand, names: list[str], args: argparse.Namespace) -> dict:  # noqa: ANN001
    """The seeded perturbed trials (module docstring): tables, CSV and a JSON summary."""
    rows, levels = [], {}
    for sigma in args.servo_std:
        for t in args.tasks:
            for o in ("sphere", "cube"):
                for m in names:
                    for k in range(args.trials):
                        seed = 10_000 + 100 * k + "abcd".index(t)
                        r, p = perturbed_task(t, o, m, seed, hand=hand, servo_std=math.radians(sigma))
                        j = r.to_json()
                        rows.append({"servo_std_deg": sigma, "seed": seed, "success": _success(j), **j})
    with open(args.out / "sim_table3_trials.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        keys = ["servo_std_deg", "task", "object", "material", "seed", "success", "dropped"]
        w.writerow([*keys, "translation_percent", "rotation_percent", "error_translation_m", "error_rotation_rad"])
        for r in rows:
            w.writerow(
                [r[k] for k in keys]
                + [r["achieved_percent"]["translation"], r["achieved_percent"]["rotation"]]
                + [r["error"]["translation_norm"], r["error"]["rotation_angle"]]
            )
    for sigma in args.servo_std:
        at = [r for r in rows if r["servo_std_deg"] == sigma]
        body = []
        for t in args.tasks:
            for o in ("sphere", "cube"):
                for m in names:
                    rs = [r for r in at if (r["task"], r["object"], r["material"]) == (t, o, m)]
                    held = [r for r in rs if not r["dropped"]]  # a dropped object's motion is its fall
                    cells = []
                    for key in ("translation", "rotation"):
                        vals = [r["achieved_percent"][key] for r in held if r["achieved_percent"][key] is not None]
                        mean, sd = _spread(vals) if vals else (math.nan, math.nan)
                        cells.append("-" if not vals else f"{mean:.1f} ± {sd:.1f}")
                    full = [1e3 * r["error"]["translation_norm"] for r in held]
                    rot = [math.degrees(r["error"]["rotation_angle"]) for r in held]
                    body.append(
                        [
                            t,
                            o,
                            m,
                            f"{sum(r['success'] for r in rs)}/{len(rs)}",
                            len(rs) - len(held),
                            *cells,
                            f"{max(full):.2f}" if full else "-",
                            f"{max(rot):.2f}" if rot else "-",
                        ]
                    )
        print(
            f"\nTable III, {args.trials} seeded trials, servo σ {sigma:g}°, μ ±10 %, COM ±1 mm "
            "(mean ± sd and max full error over the trials that kept the object)"
        )
        print(
            table(
                [
                    "task",
                    "object",
                    "material",
                    "success",
                    "drops",
                    "T along cmd [%]",
                    "R along cmd [%]",
                    "max full T error [mm]",
                    "max full R error [deg]",
                ],
                body,
            )
        )
        rate = {
            m: sum(r["success"] for r in at if r["material"] == m) / max(1, sum(r["material"] == m for r in at))
            for m in names
        }
        levels[sigma] = rate
        print("success rate per material: " + ", ".join(f"{m} {100 * v:.0f} %" for m, v in rate.items()))
    order = [m for m in ("dragon-skin-30", "ecoflex-00-50", "ecoflex-00-30") if m in names]
    claim = {}
    for sigma, rate in levels.items():
        v = [rate[m] for m in order]
        rising = all(a <= b for a, b in zip(v, v[1:], strict=False)) and v[0] < v[-1]
        same = len(set(v)) == 1
        claim[sigma] = "reproduced" if rising else "not distinguished (equal rates)" if same else "not reproduced"
        print(f"'softer -> higher success' at servo σ {sigma:g}°: {claim[sigma]}")
    return {
        "trials": args.trials,
        "success_error": SUCCESS_ERROR,
        "success_rate": {str(s): r for s, r in levels.items()},
        "softer_higher_success": {str(s): c for s, c in claim.items()},
        "n_runs": len(rows),
    }


if __name__ == "__main__":
    sys.exit(main())
