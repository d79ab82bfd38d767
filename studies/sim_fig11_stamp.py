"""Fig. 11 in MuJoCo: the contact's track on the fingertip through each task, and its patch area.

The paper's stamping test (Fig. 11) inks the pad and reads the mark on the object: clear (held),
elongated (rolled) or smeared (escaped), and reports the mark's area per material ("softer
fingertip has larger contact area"). Here (graspopt.sim.stamp.stamp_task) MuJoCo's contact
point is tracked in the pad's and the object's frames at every plan step of the paper's four
tasks, with the 70 mm sphere and cube and each material; a task is held / rolled / escaped by
the rules in graspopt.sim.stamp, and the patch area comes from the measured penetration
(Hertz: a = √(R* δ); π a² on the sphere, the strip 2 a L on the cube's face).

Runs the nominal tasks, then ``--trials`` seeded perturbed trials per task (graspopt.sim.perturb,
servo σ ``--servo-std``, 2° by default: at 0.5° every task is held), and reports the classes per
material. Writes ``sim_fig11_stamp.csv`` and ``sim_fig11_stamp.png`` (the nominal tracks on
each pad).

    python studies/sim_fig11_stamp.py [--out DIR] [--trials 5] [--servo-std 2] [--task a b c d]
        [--object sphere cube] [--json]
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import time
from collections import Counter
from pathlib import Path

from graspopt.contact.materials import materials
from graspopt.sim.stamp import CLASSES, stamp_task
from graspopt.units import table

ORDER = ("dragon-skin-30", "ecoflex-00-50", "ecoflex-00-30")  # hardest first


def _row(r, seed) -> dict:  # noqa: ANN001
    mm = lambda v: None if v is None else 1e3 * v  # noqa: E731
    return {
        "task": r.task,
        "object": r.object_name,
        "material": r.material,
        "seed": seed,
        "label": r.label,
        "dropped": r.dropped,
        "fingers": {
            f: {
                "label": s.label,
                "patch_radius_mm": 1e3 * s.patch_radius,
                "patch_area_mm2": 1e6 * s.patch_area,
                "pad_travel_mm": mm(s.pad_travel),
                "object_travel_mm": mm(s.object_travel),
                "slip_mm": mm(s.slip),
                "lost": s.lost,
            }
            for f, s in r.fingers.items()
        },
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "out" / "sim")
    parser.add_argument("--trials", type=int, default=5, help="seeded perturbed trials per task (0: none)")
    parser.add_argument("--servo-std", type=float, default=2.0, help="servo σ of the perturbed trials [deg]")
    parser.add_argument("--task", nargs="+", default=list("abcd"), choices=list("abcd"))
    parser.add_argument("--object", nargs="+", default=["sphere", "cube"], choices=["sphere", "cube"])
    parser.add_argument("--json", action="store_true", help="print the summary as JSON on the last line")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    names = [m.name for m in materials()]
    nominal = [stamp_task(t, o, m) for t in args.task for o in args.object for m in names]
    trials = [
        (stamp_task(t, o, m, seed=10_000 + 100 * k + "abcd".index(t), servo_std=math.radians(args.servo_std)), k)
        for t in args.task
        for o in args.object
        for m in names
        for k in range(args.trials)
    ]
    rows = [_row(r, None) for r in nominal] + [_row(r, 10_000 + 100 * k + "abcd".index(r.task)) for r, k in trials]
    with open(args.out / "sim_fig11_stamp.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            ["task", "object", "material", "seed", "label", "dropped", "finger", "finger_label"]
            + ["patch_area_mm2", "pad_travel_mm", "object_travel_mm", "slip_mm", "lost"]
        )
        for r in rows:
            for f, s in r["fingers"].items():
                w.writerow(
                    [r[k] for k in ("task", "object", "material", "seed", "label", "dropped")]
                    + [f, s["label"], s["patch_area_mm2"], s["pad_travel_mm"], s["object_travel_mm"]]
                    + [s["slip_mm"], s["lost"]]
                )
    # Patch area per material and object, nominal runs (mean over tasks and fingers).
    area = {}
    for o in args.object:
        for m in names:
            vals = [s.patch_area for r in nominal if (r.object_name, r.material) == (o, m) for s in r.fingers.values()]
            area[o, m] = 1e6 * sum(vals) / len(vals)
    body = []
    for o in args.object:
        for m in names:
            nom = Counter(r.label for r in nominal if (r.object_name, r.material) == (o, m))
            per = Counter(r.label for r, _ in trials if (r.object_name, r.material) == (o, m))
            travel = [
                s.pad_travel for r in nominal if (r.object_name, r.material) == (o, m) for s in r.fingers.values()
            ]
            body.append(
                [
                    o,
                    m,
                    f"{area[o, m]:.1f}",
                    " / ".join(str(nom[c]) for c in CLASSES),
                    " / ".join(str(per[c]) for c in CLASSES) if trials else "-",
                    f"{1e3 * max(t for t in travel if t is not None):.2f}",
                ]
            )
    print("Fig. 11 in MuJoCo: contact patch area at the settled grasp and the task classes")
    print(
        table(
            [
                "object",
                "material",
                "patch area [mm²]",
                "nominal held / rolled / escaped",
                f"perturbed (σ {args.servo_std:g}°, {args.trials} seeds) held / rolled / escaped",
                "max nominal pad travel [mm]",
            ],
            body,
        )
    )
    larger = {
        o: all(area[o, a] < area[o, b] for a, b in zip(ORDER, ORDER[1:], strict=False) if a in names and b in names)
        for o in args.object
    }
    held_rate = {
        m: sum(r.label == "held" for r, _ in trials if r.material == m)
        / max(1, sum(r.material == m for r, _ in trials))
        for m in names
    }
    print("softer -> larger contact area: " + ", ".join(f"{o} {'yes' if v else 'NO'}" for o, v in larger.items()))
    if trials:
        print("held rate of the perturbed trials: " + ", ".join(f"{m} {100 * v:.0f} %" for m, v in held_rate.items()))
    _figure(args.out / "sim_fig11_stamp.png", nominal, names)
    print(f"wrote {args.out / 'sim_fig11_stamp.csv'} and .png; {time.perf_counter() - t0:.1f} s")
    if args.json:
        print(
            json.dumps(
                {
                    "patch_area_mm2": {f"{o}/{m}": v for (o, m), v in area.items()},
                    "softer_larger_area": larger,
                    "nominal_classes": {f"{r.task}/{r.object_name}/{r.material}": r.label for r in nominal},
                    "perturbed_held_rate": held_rate if trials else None,
                    "servo_std_deg": args.servo_std,
                    "trials": args.trials,
                }
            )
        )
    return 0


def _figure(path: Path, nominal: list, names: list[str]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    objects = sorted({r.object_name for r in nominal}, reverse=True)
    fig, axes = plt.subplots(len(objects), len(names), figsize=(3 * len(names), 3 * len(objects)), squeeze=False)
    for i, o in enumerate(objects):
        for j, m in enumerate(names):
            ax = axes[i][j]
            for r in (r for r in nominal if (r.object_name, r.material) == (o, m)):
                for f, s in r.fingers.items():
                    tr = s.track - s.track[0]
                    ax.plot(1e3 * tr[:, 1], 1e3 * tr[:, 2], lw=1, label=f"{r.task}{f}")
                a = 1e3 * next(iter(r.fingers.values())).patch_radius
            ax.add_patch(plt.Circle((0, 0), a, fill=False, ls="--", color="k"))
            ax.set_aspect("equal")
            ax.set_xlim(-1.2 * a, 1.2 * a)
            ax.set_ylim(-1.2 * a, 1.2 * a)
            ax.set_title(f"{o}, {m}", fontsize=8)
            ax.set_xlabel("across the pad [mm]", fontsize=7)
            ax.set_ylabel("along L4 [mm]", fontsize=7)
    axes[0][0].legend(fontsize=5, ncol=2)
    fig.suptitle("contact track on the pad from its start (dashed: the patch radius a)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
