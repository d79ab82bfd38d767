"""Fig. 9 in MuJoCo: widen the intersection angle φ of the distal phalanges until the sphere drops.

The paper (sec. IV-B): the hand holds the 70 mm sphere with parallel distal phalanges and
the distal joints close step by step, widening φ, until the object drops (Fig. 9; Fig. 7
is the same with its equilibrium model). Here (graspopt.sim.experiments.phi_drop): φ grows
by 1° per step at 10°/s, each pad tilted by φ/2 and rolled on the sphere at the same
squeeze, per material, with gravity (the experiment: a 10 mm fall is a drop) and without
(the equilibrium of Fig. 7's model: a 1 mm escape from the pads is a loss). Printed beside
what the model predicts without gravity, φ = 2λ = 2 atan μ (model.md, "Figure 7").

Writes ``sim_fig9_phi.csv`` and ``sim_fig9_phi.png`` (Fig. 9-like: success / failure
against φ per material).

    python studies/sim_fig9_phi.py [--out DIR]
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from pathlib import Path

from graspopt.contact.materials import get_material, materials
from graspopt.model.hand import load_hand
from graspopt.sim.experiments import phi_drop
from graspopt.units import table


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "out" / "sim")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    hand = load_hand()
    names = [m.name for m in materials()]
    trials = {(m, g): phi_drop(m, gravity=g, hand=hand) for m in names for g in (True, False)}
    with open(args.out / "sim_fig9_phi.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            [
                "material",
                "gravity",
                "dropped",
                "phi_commanded_rad",
                "phi_measured_rad",
                "reason",
                "grip_force_N",
                "force_while_held_N",
            ]
        )
        for (m, g), t in trials.items():
            w.writerow([m, g, t.dropped, t.phi_commanded, t.phi_measured, t.reason, t.grip_force, t.force_while_held()])
    rows = []
    for m in names:
        lam = get_material(m).friction_angle
        with_g, without = trials[m, True], trials[m, False]

        def cell(t) -> str:  # noqa: ANN001
            phi = math.degrees(t.phi_measured)
            return f"{phi:.1f}" if t.dropped else f"none up to {phi:.0f}"

        rows.append(
            [
                m,
                f"{get_material(m).friction_coefficient:.3f}",
                cell(with_g),
                cell(without),
                f"{math.degrees(2 * lam):.1f}",
                f"{with_g.grip_force:.2f}",
                f"{with_g.force_while_held():.2f}",
                f"{math.degrees(_coulomb_phi(get_material(m).friction_coefficient, with_g.force_while_held())):.1f}",
            ]
        )
    print("φ (angle between the distal links, measured in MuJoCo) when the sphere is lost [deg]")
    print(
        table(
            [
                "material",
                "μ",
                "MuJoCo, gravity (drop)",
                "MuJoCo, no gravity (escape)",
                "model 2λ",
                "grip after settle [N]",
                "pad force, last held step [N]",
                "Coulomb φ at that force",
            ],
            rows,
        )
    )
    _figure(args.out / "sim_fig9_phi.png", names, trials)
    print(f"wrote {args.out / 'sim_fig9_phi.csv'} and .png; {time.perf_counter() - t0:.1f} s")
    return 0


def _coulomb_phi(mu: float, force: float) -> float:
    """φ where two pads pressing with ``force`` each stop holding the sphere's weight [rad].

    Rigid Coulomb statics of the tilted pads (each normal tilted ψ = φ/2 below horizontal):
    ``2 N (μ cos ψ − sin ψ) = m g``; solved for ψ by bisection.
    """
    from graspopt.contact.materials import DEFAULT_OBJECT_MASS, STANDARD_GRAVITY

    need = DEFAULT_OBJECT_MASS * STANDARD_GRAVITY / (2.0 * force)
    lo, hi = 0.0, math.atan(mu)
    if mu < need:
        return 0.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if mu * math.cos(mid) - math.sin(mid) >= need else (lo, mid)
    return 2.0 * lo


def _figure(path: Path, names: list[str], trials: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.2))
    for i, m in enumerate(names):
        for off, g, label in ((0.15, True, "gravity"), (-0.15, False, "no gravity")):
            t = trials[m, g]
            end = math.degrees(t.phi_measured)
            ax.barh(
                i + off,
                end,
                height=0.25,
                color="tab:green" if g else "tab:olive",
                label=f"held ({label})" if i == 0 else None,
            )
            if t.dropped:
                ax.barh(
                    i + off,
                    140 - end,
                    left=end,
                    height=0.25,
                    color="tab:red",
                    alpha=0.5 if g else 0.3,
                    label=f"lost ({label})" if i == 0 else None,
                )
        ax.plot(
            [math.degrees(2 * get_material(m).friction_angle)] * 2,
            [i - 0.35, i + 0.35],
            "k--",
            label="model 2λ" if i == 0 else None,
        )
    ax.set_yticks(range(len(names)), names)
    ax.set_xlim(0, 140)
    ax.set_xlabel("intersection angle φ [deg]")
    ax.set_title("grasp against φ in MuJoCo (Fig. 9's experiment)")
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
