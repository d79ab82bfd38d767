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

The Allegro hand (example-robot-data; the simulation builds generated hands only, so the Allegro
runs the model alone): a grasp of index, middle and thumb, and one of all four fingers, is the
first of 10^5 seeded random configurations whose pads face their contacts' centroid (within 45°,
70° for four), whose contacts are 3–12 cm apart and that the n-finger model holds with a margin of at least 5°
without a load; then one joint of the index finger
turns in 1° steps until the model loses equilibrium.

Writes ``nfinger_sweeps.csv``.

    python studies/nfinger_sweeps.py [--out DIR] [--quick]
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from pathlib import Path

import numpy as np

from graspopt.contact.fingertips import contact_frames
from graspopt.contact.materials import resolve_contact
from graspopt.contact.wrench import gravity_wrench, object_mass, wrench_equilibrium
from graspopt.model.generator import HandParameters
from graspopt.model.hand import load_hand
from graspopt.model.objects import Sphere
from graspopt.units import table

_TOL = 1e-3  # [rad] bisection tolerance of the n >= 3 solver here (a sweep has tens of steps)


def first_loss(changes: np.ndarray, holds: np.ndarray) -> float:
    lost = np.flatnonzero(~np.asarray(holds))
    return float(changes[lost[0]]) if lost.size else math.nan


#: A pad that MuJoCo measures below this force has lost the sphere [N] (chosen: 1 % of the grip).
_TOUCH = 0.02


def model_on_sweep(hand, sweep, material: str) -> tuple[np.ndarray, np.ndarray]:  # noqa: ANN001
    """(holds without a load, holds with the weight) per recorded step, with the fingers MuJoCo
    sees touching the sphere; with the weight each pad presses at most with their mean force."""
    c = resolve_contact(material)
    mu, r = c.friction_coefficient, c.clearance_radius
    names = [f.name for f in hand.fingers]
    weight = gravity_wrench(object_mass(Sphere()), sweep.com)
    free, loaded = [], []
    for q, force in zip(sweep.q, sweep.pad_force, strict=True):
        touching = [f for f, v in zip(names, force, strict=True) if v > _TOUCH]
        if len(touching) < 2:
            free.append(False)
            loaded.append(False)
            continue
        fr = contact_frames(hand, q, tuple(touching))
        frames = [fr[f] for f in touching]
        grip = float(np.mean(force[force > _TOUCH]))
        free.append(bool(wrench_equilibrium(frames, mu, r, tolerance=_TOL).holds))
        loaded.append(bool(wrench_equilibrium(frames, mu, r, weight, grip_force=grip, tolerance=_TOL).holds))
    return np.array(free), np.array(loaded)


def allegro_grasp(hand, fingers: tuple[str, ...], material: str, seed: int, tries: int, within: float = 45.0):  # noqa: ANN001, ANN201
    """The first seeded configuration whose pads face their contacts' centroid (each normal within
    ``within`` degrees of it), whose contacts are 3–12 cm apart, and that the model holds by 5°
    without a load."""
    c = resolve_contact(material)
    q = np.random.default_rng(seed).uniform(hand.lower, hand.upper, (100_000, hand.nq))
    fr = contact_frames(hand, q, fingers)
    pts = np.stack([fr[f].point for f in fingers], axis=1)  # (N, n, 3)
    nrm = np.stack([fr[f].normal for f in fingers], axis=1)
    to = pts.mean(axis=1, keepdims=True) - pts
    facing = np.einsum("bic,bic->bi", to, nrm) / np.linalg.norm(to, axis=-1) >= math.cos(math.radians(within))
    iu = np.triu_indices(len(fingers), 1)
    dist = np.linalg.norm(pts[:, :, None] - pts[:, None], axis=-1)[:, iu[0], iu[1]]
    ok = facing.all(axis=1) & (dist.min(axis=1) >= 0.03) & (dist.max(axis=1) <= 0.12)
    for k in np.flatnonzero(ok)[:tries]:
        f = contact_frames(hand, q[k], fingers)
        res = wrench_equilibrium([f[x] for x in fingers], c.friction_coefficient, c.clearance_radius, tolerance=_TOL)
        if float(res.margin) >= math.radians(5.0):
            return q[k]
    return None


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "out" / "sim")
    parser.add_argument("--quick", action="store_true", help="one sweep per hand (smoke run)")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    deg = math.degrees
    rows, out = [], []
    from graspopt.sim.nfinger import joint_drop

    sweeps = [("ecoflex-00-30", 0, 1), ("ecoflex-00-30", 2, -1), ("dragon-skin-30", 0, 1)]
    for n in (3, 4):
        for material, joint, direction in sweeps[:1] if args.quick else sweeps:
            params = HandParameters(name=f"ring{n}", n_fingers=n)
            hand, sw = joint_drop(params, material, joint=joint, direction=direction)
            free, loaded = model_on_sweep(hand, sw, material)
            drop = sw.angle if sw.dropped else math.nan
            a, b = first_loss(sw.changes, free), first_loss(sw.changes, loaded)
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
    allegro = load_hand("allegro-right")
    rows = []
    for fingers in (("index", "middle", "thumb"), ("index", "middle", "ring", "thumb")):
        material = "ecoflex-00-30"
        within = 45.0 if len(fingers) == 3 else 70.0  # the Allegro's three long fingers stand side by side
        q0 = allegro_grasp(allegro, fingers, material, seed=len(fingers), tries=5 if args.quick else 40, within=within)
        if q0 is None:
            rows.append(["+".join(fingers), material, "no holding grasp found", "", ""])
            continue
        c = resolve_contact(material)
        joint = allegro.finger("index").q_indices[1]
        steps = np.radians(np.arange(0.0, 61.0 if not args.quick else 6.0, 1.0))
        loss = {}
        for load in (None, "gravity"):
            lost = math.nan
            for dq in steps:
                q = q0.copy()
                q[joint] = min(allegro.upper[joint], q0[joint] + dq)
                fr = contact_frames(allegro, q, fingers)
                frames = [fr[f] for f in fingers]
                w = None
                if load:
                    w = gravity_wrench(object_mass(Sphere()), np.mean([f.point for f in frames], axis=0))
                res = wrench_equilibrium(frames, c.friction_coefficient, c.clearance_radius, w, tolerance=_TOL)
                if not res.holds:
                    lost = float(dq)
                    break
            loss[load] = lost
        rows.append(
            ["+".join(fingers), material, f"{deg(loss[None]):.0f}", f"{deg(loss['gravity']):.0f}", "index joint 2 +"]
        )
        out.append(["allegro " + "+".join(fingers), material, math.nan, loss[None], loss["gravity"]])
    print("Allegro (model only): joint change [deg] where equilibrium is lost (nan: held over the sweep)")
    print(table(["fingers", "material", "no load", "gravity (COM at the contacts' centroid)", "joint"], rows))
    with open(args.out / "nfinger_sweeps.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["case", "material", "mujoco_drop_rad", "model_no_load_rad", "model_gravity_rad"])
        w.writerows(out)
    print(f"wrote {args.out / 'nfinger_sweeps.csv'}; {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
