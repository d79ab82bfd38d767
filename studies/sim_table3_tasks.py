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

    python studies/sim_table3_tasks.py [--out DIR] [--no-pictures]
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")  # headless offscreen rendering; before mujoco

from graspopt.contact.materials import materials
from graspopt.model.hand import load_hand
from graspopt.planning.tasks import PAPER_TABLE_III
from graspopt.sim.run import simulate_task, text_table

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
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
