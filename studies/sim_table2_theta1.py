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

**Why MuJoCo (Table II's protocol) and the continuation (object held) differ.** The
continuation re-solves θ2–θ4 at every step so that the contact stays on the sphere with β
fixed; it has no forces and ends where no line lies in both friction cones. In Table II's
protocol θ2–θ4 hold: finger A's pad swings on an arc about its yaw axis, away from the sphere,
the squeeze relaxes, and the sphere falls when the grip can no longer carry it — when the pad
normal force reaches Coulomb's minimum ``m g / (2 μ)``. The study prints the measured pad
force in the last 2° before each drop beside that minimum: a drop at the minimum is a grip
loss, not the cone exit the continuation models.

With ``--variant`` (default) the same trials run on the calibrated variant
``HandParameters(base_radius=b)``, b fitted as in studies/calibration.py (protocol
"table1+one-table2"); the prototype (75 mm) is unchanged.

With ``--pad slide`` (or ``ball``) the fingertips are graspopt.sim.clearance_pad's pads on a
joint with clearance instead of the welded capsule (files ``sim_table2_theta1_<pad>.*``).

    python studies/sim_table2_theta1.py [--out DIR] [--trials 5] [--no-variant] [--material ...] [--pad ...] [--json]
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from graspopt.contact.materials import (
    DEFAULT_OBJECT_MASS,
    STANDARD_GRAVITY,
    TABLE_I_THETA1_DOMAIN_DEG,
    TABLE_II_THETA1_DOMAIN_DEG,
    materials,
    resolve_contact,
)
from graspopt.model.generator import PROTOTYPE
from graspopt.model.hand import load_hand
from graspopt.model.objects import Sphere
from graspopt.planning.calibration import SOFTNESS_ORDER, fit_base_radius
from graspopt.planning.continuation import continuation_domain
from graspopt.planning.domain import analytic_domain
from graspopt.planning.start import initial_grasp
from graspopt.sim.clearance_pad import PAD_VARIANTS
from graspopt.sim.experiments import theta1_drop
from graspopt.sim.model import SimSettings
from graspopt.units import table


def force_before_drop(trial, window: float = math.radians(2.0)) -> float | None:  # noqa: ANN001
    """Median normal force on the turning pad over the last ``window`` [rad] before the drop [N].

    The median: the sliding pad's force chatters (stick-slip, brief separations) just before a drop.
    """
    if not trial.dropped or not trial.history:
        return None
    end = trial.history[-1][0]
    near = [fa for a, fa, _ in trial.history if abs(end - a) <= window]
    return float(np.median(near)) if near else None


def sweep(hand, names: list[str], n: int, pad: str = "capsule") -> dict:  # noqa: ANN001
    """n perturbed θ1 trials per material and direction on ``hand``, with the pad variant ``pad``."""
    s = SimSettings(pad=pad)
    return {
        (m, d): [theta1_drop(m, d, seed=1000 * (d > 0) + k, hand=hand, settings=s) for k in range(n)]
        for m in names
        for d in (-1, 1)
    }


def summarise(hand, names: list[str], trials: dict) -> list[dict]:  # noqa: ANN001
    """Per material: MuJoCo's drop angles, the model's domains, the grip at the drop."""
    grasp = initial_grasp(hand, Sphere())
    out = []
    for m in names:
        lo = np.array([math.degrees(t.angle) for t in trials[m, -1]])
        hi = np.array([math.degrees(t.angle) for t in trials[m, 1]])
        dom = analytic_domain(hand, grasp, m, "A")
        cont = continuation_domain(hand, grasp, m, "A")
        forces = [f for d in (-1, 1) for t in trials[m, d] if (f := force_before_drop(t)) is not None]
        mu = resolve_contact(m).friction_coefficient
        deg = lambda d: [math.degrees(d[0]), math.degrees(d[1])] if d else None  # noqa: E731
        out.append(
            {
                "material": m,
                "mujoco_deg": [float(lo.mean()), float(hi.mean())],
                "mujoco_std_deg": [float(lo.std()), float(hi.std())],
                "all_dropped": all(t.dropped for d in (-1, 1) for t in trials[m, d]),
                "paper_table2_deg": list(TABLE_II_THETA1_DOMAIN_DEG[m]),
                "paper_table1_deg": list(TABLE_I_THETA1_DOMAIN_DEG[m]),
                "analytic_main_deg": deg(dom.main),
                "analytic_sub_deg": deg(dom.sub),
                "continuation_main_deg": deg(cont.main),
                "continuation_sub_deg": deg(cont.sub),
                "grip_force_N": float(np.mean([t.grip_force for d in (-1, 1) for t in trials[m, d]])),
                "pad_force_before_drop_N": float(np.mean(forces)) if forces else None,
                "coulomb_minimum_N": DEFAULT_OBJECT_MASS * STANDARD_GRAVITY / (2.0 * mu),
            }
        )
    return out


def print_table(title: str, rows: list[dict]) -> None:
    fmt = lambda d: "[{:.1f} {:.1f}]".format(*d) if d else "empty"  # noqa: E731
    print(title)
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
                "continuation main (object held)",
                "pad force, last 2° before drop (median) [N]",
                "Coulomb min mg/2μ [N]",
            ],
            [
                [
                    r["material"],
                    fmt(r["mujoco_deg"]),
                    "±{:.1f} / ±{:.1f}".format(*r["mujoco_std_deg"]),
                    "yes" if r["all_dropped"] else "NO (limit reached)",
                    "[{:g} {:g}]".format(*r["paper_table2_deg"]),
                    "[{:g} {:g}]".format(*r["paper_table1_deg"]),
                    fmt(r["analytic_main_deg"]),
                    fmt(r["continuation_main_deg"]),
                    "-" if r["pad_force_before_drop_N"] is None else f"{r['pad_force_before_drop_N']:.2f}",
                    f"{r['coulomb_minimum_N']:.2f}",
                ]
                for r in rows
            ],
        )
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "out" / "sim")
    parser.add_argument("--trials", type=int, default=5)
    parser.add_argument("--material", nargs="+", default=[m.name for m in materials()])
    parser.add_argument("--no-variant", action="store_true", help="skip the calibrated base-distance variant")
    parser.add_argument("--pad", default="capsule", choices=PAD_VARIANTS, help="pad variant (sim.clearance_pad)")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON on the last line")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    hand = load_hand()
    names = list(args.material)
    trials = sweep(hand, names, args.trials, args.pad)
    stem = "sim_table2_theta1" + ("" if args.pad == "capsule" else f"_{args.pad}")
    hands = {"prototype": (PROTOTYPE.base_radius, trials)}
    if not args.no_variant:
        mu = {m: resolve_contact(m).friction_coefficient for m in SOFTNESS_ORDER}
        b = fit_base_radius(mu, ["ecoflex-00-50"], resolution=1e-4)  # protocol "table1+one-table2"
        variant = load_hand(PROTOTYPE.with_(base_radius=b, name="calibrated_prototype"))
        hands["calibrated"] = (b, sweep(variant, names, args.trials, args.pad))
    with open(args.out / f"{stem}.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            ["hand", "base_radius_m", "material", "direction", "seed", "dropped", "theta1_at_drop_rad"]
            + ["settle_dropped", "grip_force_N", "pad_force_before_drop_N"]
        )
        for label, (b, ts_all) in hands.items():
            for (m, d), ts in ts_all.items():
                for t in ts:
                    w.writerow(
                        [label, b, m, d, t.seed, t.dropped, t.angle, t.settle_dropped, t.grip_force]
                        + [force_before_drop(t)]
                    )
    summary = {}
    for label, (b, ts_all) in hands.items():
        h = hand if label == "prototype" else load_hand(PROTOTYPE.with_(base_radius=b, name="calibrated_prototype"))
        rows = summarise(h, names, ts_all)
        summary[label] = {"base_radius_mm": 1e3 * b, "rows": rows}
        print_table(
            f"\n{label} (base distance {1e3 * b:.1f} mm, {args.pad} pad): θ1 of finger A at the drop, "
            f"mean of {args.trials} perturbed trials per direction [deg]",
            rows,
        )
    for label, data in summary.items():
        ratios = [
            f"{r['material']} {r['pad_force_before_drop_N'] / r['coulomb_minimum_N']:.2f}"
            for r in data["rows"]
            if r["pad_force_before_drop_N"] is not None
        ]
        data["force_over_coulomb_minimum"] = ratios
        print(
            f"{label}: pad force before the drop / Coulomb's minimum m g / (2 μ): {', '.join(ratios) or 'no drop'} "
            "(≈ 1: the grip was lost; the continuation, object held, ends at the cone exit instead)"
        )
    _figure(
        args.out / f"{stem}.png",
        names,
        {r["material"]: r["mujoco_deg"] for r in summary["prototype"]["rows"]},
    )
    print(f"wrote {args.out / stem}.csv and .png; {time.perf_counter() - t0:.1f} s")
    summary["pad"] = args.pad
    if args.json:
        print(json.dumps(summary))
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
