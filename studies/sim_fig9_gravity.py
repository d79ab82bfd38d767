"""Fig. 9 with gravity: the 16-line test and the gravity model against MuJoCo's drop angles.

MuJoCo (graspopt.sim.experiments.phi_drop, gravity on, the study sim_fig9_phi.py): the hand
holds the 70 mm sphere and the distal phalanges close until it drops; the drop angle φ is the
angle between the distal links then. Two models predict it:

- the paper's 16-line test (no load): φ = 2λ whatever r (model.md, "Figure 7"), checked here by
  running :func:`graspopt.contact.cones.pair_equilibrium` on the same frames;
- the gravity model (:func:`graspopt.contact.wrench.wrench_equilibrium`, the sphere's weight
  m g at its centre, gravity −z): each pad pushes at most with the pad force MuJoCo measured at
  that step of the sweep (the grip grows as the pads close: the model is given the force the
  hand applies), and, as a second variant, with the fixed default grip force of the Hertz model
  (:data:`graspopt.contact.materials.DEFAULT_GRIP_FORCE`).

The model's frames are those of the sweep: both pads touch the sphere (70 mm, centre at the
origin) at the tangency of pads tilted by ψ = φ/2 below the horizontal, facing each other
along x, with the material's clearance radius r. A model's predicted φ is the first φ of the
measured sweep (0.1° grid between its steps) where the model fails; past the last measured
step the last measured force is kept.

Writes ``sim_fig9_gravity.csv``.

    python studies/sim_fig9_gravity.py [--out DIR]
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from pathlib import Path

import numpy as np

from graspopt.contact.cones import pair_equilibrium
from graspopt.contact.frames import ContactFrame
from graspopt.contact.materials import DEFAULT_GRIP_FORCE, materials, resolve_contact
from graspopt.contact.wrench import gravity_wrench, object_mass, wrench_equilibrium
from graspopt.model.hand import load_hand
from graspopt.model.objects import Sphere
from graspopt.sim.experiments import phi_drop
from graspopt.units import table

_GRID = math.radians(0.1)  # [rad] φ grid of the model's predictions


def pads(phi: np.ndarray, radius: float) -> list[ContactFrame]:
    """The two pads at intersection angle φ ``(N,)``: tilted ψ = φ/2 down, on the sphere."""
    psi = 0.5 * np.asarray(phi, dtype=float)
    c, s, z = np.cos(psi), np.sin(psi), np.zeros_like(psi)
    out = []
    for side in (1.0, -1.0):  # A at −x facing +x, B at +x facing −x
        n = np.stack([side * c, z, -s], axis=-1)
        t1 = np.stack([side * s, z, c], axis=-1)  # along the distal link, upwards
        out.append(ContactFrame(-radius * n, n, t1))
    return out


def predicted(phi: np.ndarray, holds: np.ndarray) -> float:
    """The first φ where the model fails [rad] (inf if it holds over the whole grid)."""
    lost = np.flatnonzero(~holds)
    return float(phi[lost[0]]) if lost.size else math.inf


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "out" / "sim")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    hand = load_hand()
    sphere = Sphere()
    weight = gravity_wrench(object_mass(sphere), [0.0, 0.0, 0.0])
    rows, csv_rows = [], []
    errors = {"lines": [], "measured": [], "fixed": []}
    for m in [x.name for x in materials()]:
        contact = resolve_contact(m)
        mu, r = contact.friction_coefficient, contact.clearance_radius
        trial = phi_drop(m, gravity=True, hand=hand)
        history = np.array(trial.history) if trial.history else np.zeros((0, 3))
        measured_phi, measured_force = history[:, 0], history[:, 1]
        grid = np.arange(_GRID, math.radians(140.0), _GRID)
        force = np.interp(grid, measured_phi, measured_force) if len(history) else np.full(grid.shape, trial.grip_force)
        force = np.maximum(force, 1e-9)  # a pad that has lost the sphere (0 N measured) grips with 1 nN
        a, b = pads(grid, sphere.half_width)
        lines = pair_equilibrium(a, b, mu, r)
        with_force = wrench_equilibrium([a, b], mu, r, weight, grip_force=force)
        fixed = wrench_equilibrium([a, b], mu, r, weight, grip_force=DEFAULT_GRIP_FORCE)
        drop = trial.phi_measured if trial.dropped else math.nan
        preds = {
            "lines": predicted(grid, lines.holds),
            "measured": predicted(grid, with_force.holds),
            "fixed": predicted(grid, fixed.holds),
        }
        for k, v in preds.items():
            errors[k].append(abs(v - drop))
        deg = math.degrees
        rows.append(
            [
                m,
                f"{mu:.3f}",
                f"{deg(drop):.1f}",
                f"{deg(preds['lines']):.1f}",
                f"{deg(preds['lines'] - drop):+.1f}",
                f"{deg(preds['measured']):.1f}",
                f"{deg(preds['measured'] - drop):+.1f}",
                f"{deg(preds['fixed']):.1f}",
                f"{deg(preds['fixed'] - drop):+.1f}",
                f"{float(np.interp(drop, measured_phi, measured_force)) if len(history) else trial.grip_force:.2f}",
            ]
        )
        csv_rows.append([m, mu, r, drop, preds["lines"], preds["measured"], preds["fixed"]])
    with open(args.out / "sim_fig9_gravity.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            [
                "material",
                "mu",
                "r_m",
                "mujoco_drop_rad",
                "lines_rad",
                "gravity_measured_grip_rad",
                "gravity_fixed_grip_rad",
            ]
        )
        w.writerows(csv_rows)
    print("φ at the drop [deg]: MuJoCo (gravity on) against the models' loss of equilibrium")
    print(
        table(
            [
                "material",
                "μ",
                "MuJoCo drop",
                "16 lines (2λ)",
                "error",
                "gravity, measured grip",
                "error",
                f"gravity, grip {DEFAULT_GRIP_FORCE:.2f} N",
                "error",
                "pad force at the drop [N]",
            ],
            rows,
        )
    )
    mean = {k: math.degrees(float(np.mean(v))) for k, v in errors.items()}
    print(
        f"mean |error| [deg]: 16 lines {mean['lines']:.1f}, gravity with the measured grip {mean['measured']:.1f}, "
        f"gravity with the fixed grip {mean['fixed']:.1f}"
    )
    print(f"wrote {args.out / 'sim_fig9_gravity.csv'}; {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
