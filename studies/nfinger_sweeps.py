"""Three- and four-finger grasps: sweep one joint until equilibrium is lost, model against MuJoCo.

Generated hands (graspopt.model.generator.HandParameters, 3 and 4 fingers) hold the 70 mm sphere
in their ring start (graspopt.planning.ring.ring_grasp). In MuJoCo (graspopt.sim.nfinger.joint_drop,
gravity on) one joint of finger A turns at 10°/s until the sphere drops. On the commanded
configurations of the same sweep the n-finger model (graspopt.contact.wrench) is evaluated
twice: without a load (the paper's squeeze, generalised) and with the sphere's weight, each pad
pressing at most with the mean pad force MuJoCo measured at that step; at each step the model
takes only the fingers whose pads MuJoCo sees touching the sphere (the model itself assumes every
fingertip it is given touches: a fingertip swung off the sphere would still "hold"). A model's loss point is
the first recorded step (every 0.5°) where it fails.

The Allegro hand, in MuJoCo too, and the generated three-finger hand at condim 3/4/6 with gravity
on and off: studies/allegro_sweeps.py.

Writes ``nfinger_sweeps.csv``.

    python studies/nfinger_sweeps.py [--out DIR] [--quick]
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from dataclasses import replace
from pathlib import Path

from graspopt.contact.materials import resolve_contact
from graspopt.contact.wrench import object_mass
from graspopt.model.generator import HandParameters
from graspopt.model.objects import Sphere
from graspopt.units import table


def _deg(x: float | None) -> float:
    return math.nan if x is None else x


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "out" / "sim")
    parser.add_argument("--quick", action="store_true", help="one sweep per hand (smoke run)")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    deg = math.degrees
    rows, out = [], []
    from graspopt.sim.nfinger import joint_drop, model_loss

    sweeps = [("ecoflex-00-30", 0, 1), ("ecoflex-00-30", 2, -1), ("dragon-skin-30", 0, 1)]
    for n in (3, 4):
        for material, joint, direction in sweeps[:1] if args.quick else sweeps:
            params = HandParameters(name=f"ring{n}", n_fingers=n)
            hand, sw = joint_drop(params, material, joint=joint, direction=direction)
            c = resolve_contact(material)
            mass = object_mass(Sphere())
            drop = sw.angle if sw.dropped else math.nan
            # the no-load model on the same (gravity-on) sweep, as this study always did
            a = _deg(model_loss(hand, replace(sw, gravity=False), c.friction_coefficient, c.clearance_radius, mass))
            b = _deg(model_loss(hand, sw, c.friction_coefficient, c.clearance_radius, mass))
            label = f"generated {n}-finger, A joint {joint + 1} {'+' if direction > 0 else '−'}"
            rows.append(
                [
                    label,
                    material,
                    f"{deg(drop):.1f}",
                    f"{deg(a):.1f}",
                    f"{deg(a - drop):+.1f}",
                    f"{deg(b):.1f}",
                    f"{deg(b - drop):+.1f}",
                ]
            )
            out.append([label, material, drop, a, b])
    print("Joint change [deg] where the sphere drops (MuJoCo) or the model loses equilibrium")
    print(
        table(
            [
                "hand, joint swept",
                "material",
                "MuJoCo drop",
                "model, no load",
                "error",
                "model, gravity at measured grip",
                "error",
            ],
            rows,
        )
    )
    with open(args.out / "nfinger_sweeps.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["case", "material", "mujoco_drop_rad", "model_no_load_rad", "model_gravity_rad"])
        w.writerows(out)
    print(f"wrote {args.out / 'nfinger_sweeps.csv'}; {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
