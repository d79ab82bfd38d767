"""Table II in MuJoCo: turn θ1 of finger A until the sphere drops, both directions.

The paper (sec. IV-B): "We actuate the base DC motor to change θ1, once the object drops, we
count that position is the limit value of θ1"; Table II is the mean of 5 trials. Here
(graspopt.sim.experiments.theta1_drop): the 70 mm sphere in the paper's start, squeezed and
settled in MuJoCo; θ1 of finger A turns at 10°/s, every other joint holds; the angle at
which the sphere has fallen 10 mm is the limit. 5 trials per direction and material, each
with a seeded perturbation of the start (object σ 0.5 mm per axis, every joint σ 0.25°).

Printed beside the paper's Table I (its model) and Table II (its experiment) and our
analytic and continuation domains (graspopt.planning.domain.analytic_domain,
graspopt.planning.continuation.continuation_domain: main = some equilibrium remains, sub = the
initial one is kept). Writes ``sim_table2_theta1.csv`` (every trial) and ``sim_table2_theta1.png``.

    python studies/sim_table2_theta1.py [--out DIR] [--trials 5]
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from pathlib import Path

import numpy as np

from graspopt.contact.materials import TABLE_I_THETA1_DOMAIN_DEG, TABLE_II_THETA1_DOMAIN_DEG, materials
from graspopt.model.hand import load_hand
from graspopt.model.objects import Sphere
from graspopt.planning.continuation import continuation_domain
from graspopt.planning.domain import analytic_domain
from graspopt.planning.start import initial_grasp
from graspopt.sim.experiments import theta1_drop
from graspopt.units import table


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "out" / "sim")
    parser.add_argument("--trials", type=int, default=5)
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    hand = load_hand()
    grasp = initial_grasp(hand, Sphere())
    names = [m.name for m in materials()]
    trials = {
        (m, d): [theta1_drop(m, d, seed=1000 * (d > 0) + k, hand=hand) for k in range(args.trials)]
        for m in names
        for d in (-1, 1)
    }
    with open(args.out / "sim_table2_theta1.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["material", "direction", "seed", "dropped", "theta1_at_drop_rad", "settle_dropped", "grip_force_N"])
        for (m, d), ts in trials.items():
            for t in ts:
                w.writerow([m, d, t.seed, t.dropped, t.angle, t.settle_dropped, t.grip_force])
    rows = []
    summary = {}
    for m in names:
        lo = np.array([math.degrees(t.angle) for t in trials[m, -1]])
        hi = np.array([math.degrees(t.angle) for t in trials[m, 1]])
        all_dropped = all(t.dropped for d in (-1, 1) for t in trials[m, d])
        dom = analytic_domain(hand, grasp, m, "A")
        cont = continuation_domain(hand, grasp, m, "A")
        fmt = lambda d: "[{:.1f} {:.1f}]".format(*map(math.degrees, d)) if d else "empty"  # noqa: E731
        summary[m] = (lo.mean(), hi.mean())
        rows.append(
            [
                m,
                f"[{lo.mean():.1f} {hi.mean():.1f}]",
                f"±{lo.std():.1f} / ±{hi.std():.1f}",
                "yes" if all_dropped else "NO (limit reached)",
                "[{:g} {:g}]".format(*TABLE_II_THETA1_DOMAIN_DEG[m]),
                "[{:g} {:g}]".format(*TABLE_I_THETA1_DOMAIN_DEG[m]),
                fmt(dom.main),
                fmt(dom.sub),
                fmt(cont.main),
                fmt(cont.sub),
                f"{np.mean([t.grip_force for d in (-1, 1) for t in trials[m, d]]):.2f}",
            ]
        )
    print(f"θ1 of finger A at the drop, mean of {args.trials} perturbed trials per direction [deg]")
    print(
        table(
            [
                "material",
                "MuJoCo [lo hi]",
                "std",
                "all dropped",
                "paper Table II (exp.)",
                "paper Table I (model)",
                "analytic main",
                "analytic sub",
                "continuation main",
                "continuation sub",
                "grip [N]",
            ],
            rows,
        )
    )
    _figure(args.out / "sim_table2_theta1.png", names, summary)
    print(f"wrote {args.out / 'sim_table2_theta1.csv'} and .png; {time.perf_counter() - t0:.1f} s")
    return 0


def _figure(path: Path, names: list[str], summary: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.5))
    for i, m in enumerate(names):
        for off, (lo, hi), label, color in (
            (-0.2, summary[m], "MuJoCo", "tab:blue"),
            (0.0, TABLE_II_THETA1_DOMAIN_DEG[m], "paper Table II", "tab:orange"),
            (0.2, TABLE_I_THETA1_DOMAIN_DEG[m], "paper Table I", "tab:gray"),
        ):
            ax.plot([i + off, i + off], [lo, hi], color=color, lw=6, label=label if i == 0 else None)
    ax.set_xticks(range(len(names)), names)
    ax.set_ylabel("θ1 at the drop [deg]")
    ax.axhline(0, color="k", lw=0.5)
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title("θ1 domain: MuJoCo (θ1 alone, 5 trials) vs the paper")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
