"""Three- and four-finger grasps in MuJoCo: where a swept joint loses the object, model against physics.

Issue 11 §2: "Of the Allegro (index, middle and thumb; all four) and of a generated three-finger
hand: sweep one joint until equilibrium is lost, and cross-check the loss point against MuJoCo
with the same hand."

Hands:
- **Generated three-finger hand** (HandParameters(n_fingers=3)) holding the 70 mm sphere in its
  ring start (graspopt.sim.nfinger.joint_drop), the sweeps of studies/nfinger_sweeps.py.
- **Allegro right hand** (example-robot-data), built in MuJoCo from the same URDF Pinocchio reads
  (graspopt.sim.urdf_hand: fixed base, position servos, pads through the model's contact points;
  only pad–object pairs collide), holding a 60 mm PLA sphere with index+middle+thumb and with
  all four fingers. The grasps: ``synthesize_grasp`` finds two-finger pinches (index+thumb and
  middle+thumb, seeds 0 and 1; it takes two fingers only), and the other fingers are added by
  damped least squares on their joints (and, where they cannot reach, on every grasping joint
  and the sphere's centre) until each contact c_f sits on the sphere with its pad normal n_f
  through the centre, ``c_f + R n_f = m`` (to 1e-9 m), inside 5 % of each joint's range from
  its limits. Of these candidates the study keeps the one the n-finger model holds with the
  largest margin against the sphere's weight (default grip 2.18 N), among those that hold
  without a load.

Each sweep turns one joint at 10°/s until the object drops (gravity on: its centre falls 10 mm;
gravity off: it moves 10 mm, the no-load case) or the joint reaches its limit, with MuJoCo's
pad–object contacts at condim 3 (sliding friction only: point contacts, the model's), 4 (plus
torsion) and 6 (plus rolling; the simulation's default). On the same recorded steps (every
0.5°) the n-finger model (graspopt.contact.wrench) is evaluated with the fingers MuJoCo sees
touching (graspopt.sim.nfinger.model_loss): without a load on the gravity-off run, against the
weight on the gravity-on run, each pad pressing at most with the mean pad force MuJoCo measured
at that step; at the commanded configuration and at the one MuJoCo's joints reached. The
model's loss point is the first recorded step where it fails ("held" when it holds up to
MuJoCo's drop or the limit).

    python studies/allegro_sweeps.py [--quick] [--json] [--out DIR]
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

from graspopt import HandParameters, Sphere, load_hand, synthesize_grasp
from graspopt.contact.fingertips import contact_frames
from graspopt.contact.materials import resolve_contact
from graspopt.contact.wrench import gravity_wrench, object_mass, wrench_equilibrium
from graspopt.errors import GraspNotFound
from graspopt.units import table

MATERIAL = "ecoflex-00-30"
#: Generated three-finger sweeps: (material, finger, joint index, direction) (nfinger_sweeps.py's).
GENERATED = [(MATERIAL, "A", 0, 1), ("dragon-skin-30", "A", 0, 1), (MATERIAL, "A", 2, -1)]
#: Allegro sweeps (finger, joint index, direction): flexion joints that press a pad into the sphere
#: or pull it away, and the thumb's rotation; each drops the tripod in MuJoCo within its limits.
ALLEGRO = [("index", 1, 1), ("middle", 2, 1), ("thumb", 1, 1), ("thumb", 0, -1)]
CASES = {"tripod": ("index", "middle", "thumb"), "four": ("index", "middle", "ring", "thumb")}
#: Design grips tried per Allegro grasp [N] (None: DEFAULT_GRIP_FORCE, 2.18 N), smallest first.
GRIPS = (None, 3.0, 4.0, 6.0)
SPHERE = Sphere(diameter=0.060)  # the size studies/any_hand.py grasps with the Allegro
_TOL = 1e-3  # [rad] bisection tolerance of the n >= 3 model along a sweep


def _on_sphere(hand, q, m, radius, fingers, move, move_centre, iterations=300):  # noqa: ANN001, ANN202
    """Damped least squares on ``c_f(q) + R n_f(q) = m`` (module docstring); returns (q, m, residual)."""
    lo, hi = hand.lower, hand.upper
    pad = 0.05 * (hi - lo)
    idx = [i for f in move for i in hand.finger(f).q_indices]

    def residual(qq, mm):  # noqa: ANN001, ANN202
        g = hand.tip_geometry(qq, list(fingers))
        return np.concatenate([g[f][0] + radius * g[f][2] - mm for f in fingers])

    q, m = q.copy(), m.copy()
    for _ in range(iterations):
        r = residual(q, m)
        if np.linalg.norm(r) < 1e-10:
            break
        cols = []
        for i in idx:  # forward differences, 1e-7 rad
            dq = np.zeros_like(q)
            dq[i] = 1e-7
            cols.append((residual(q + dq, m) - r) / 1e-7)
        J = np.array(cols).T
        if move_centre:
            J = np.hstack([J, np.tile(-np.eye(3), (len(fingers), 1))])
        step = -J.T @ np.linalg.solve(J @ J.T + 1e-6 * np.eye(len(r)), r)
        q[idx] = np.clip(q[idx] + step[: len(idx)], lo[idx] + pad[idx], hi[idx] - pad[idx])
        if move_centre:
            m = m + step[len(idx) :]
    return q, m, float(np.linalg.norm(residual(q, m)))


def allegro_grasps(hand, fingers, quick, start=None):  # noqa: ANN001, ANN201
    """Candidate grasps (q, centre, no-load margin, gravity margin) of ``fingers`` on SPHERE, best first.

    ``start``: a grasp of fewer fingers (the tripod's) to add the others to, as a candidate too.
    """
    c = resolve_contact(MATERIAL, fingertip_radius=hand.finger("index").tip_radius)
    mass = object_mass(SPHERE)
    radius = SPHERE.diameter / 2
    found = []
    pinches = [("index", "thumb"), ("middle", "thumb")]
    starts = [] if start is None else [(start["fingers"], start["name"], None, start["q"], start["centre"])]
    for pair in pinches[:1] if quick else pinches:
        for seed in (0,) if quick else (0, 1):
            try:
                g = synthesize_grasp(hand, SPHERE, MATERIAL, fingers=pair, seed=seed)
            except GraspNotFound:
                continue
            starts.append((pair, "+".join(pair), seed, g.q, g.obj.com))
    for have, name, seed, q0, m0 in starts:
        extra = [f for f in fingers if f not in have]
        q, m, e = _on_sphere(hand, q0, m0, radius, fingers, extra, False)
        if e > 1e-9:
            q, m, e = _on_sphere(hand, q, m, radius, fingers, fingers, True)
        if e > 1e-9:
            continue
        fr = contact_frames(hand, q, fingers)
        frames = [fr[f] for f in fingers]
        free = wrench_equilibrium(frames, c.friction_coefficient, c.clearance_radius, tolerance=_TOL)
        loaded = wrench_equilibrium(
            frames, c.friction_coefficient, c.clearance_radius, gravity_wrench(mass, m), tolerance=_TOL
        )
        found.append(
            {
                "fingers": fingers,
                "pinch": name,
                "seed": seed,
                "q": q,
                "centre": m,
                "residual_m": e,
                "margin_no_load_rad": float(free.margin),
                "margin_gravity_rad": float(loaded.margin),
                "holds": bool(free.holds),
            }
        )
    found = [f for f in found if f["holds"]]
    return sorted(found, key=lambda f: -f["margin_gravity_rad"])


def settling_grip(hand, g, obj, condim):  # noqa: ANN001, ANN201
    """The smallest design grip [N] of GRIPS (None: the default 2.18 N) at which MuJoCo holds the grasp
    ``g`` after settling with gravity on; None and False if none does."""
    from graspopt.sim.model import SimSettings
    from graspopt.sim.run import Simulation, squeeze_depths
    from graspopt.sim.urdf_hand import build_hand_model, squeezed_contacts

    for grip in GRIPS:
        sim = build_hand_model(
            hand, obj, MATERIAL, SimSettings(condim=condim, object_mass=object_mass(obj), grip_force=grip)
        )
        run = Simulation(sim, g["q"])
        run.grasp(squeezed_contacts(hand, g["q"], squeeze_depths(sim, hand, g["q"], g["fingers"])), gravity=True)
        if not run.dropped:
            return grip, True
    return None, False


def _fmt(x: float | None) -> str:
    return "held" if x is None else f"{math.degrees(x):.1f}"


def _err(model: float | None, drop: float | None) -> str:
    return "" if model is None or drop is None else f"{math.degrees(model - drop):+.1f}"


def summarise(rows: list[dict]) -> list[dict]:
    """Per (hand, gravity, condim): the model's signed and absolute error against MuJoCo's drop [rad]
    over the sweeps where both lose (commanded q), and how many the model held up to the drop."""
    out = []
    order = list(dict.fromkeys(r["hand"] for r in rows))  # the order the hands ran in
    keys = sorted(
        {(r["hand"], r["gravity"], r["condim"]) for r in rows}, key=lambda k: (order.index(k[0]), not k[1], k[2])
    )
    for hand, gravity, condim in keys:
        group = [r for r in rows if (r["hand"], r["gravity"], r["condim"]) == (hand, gravity, condim)]
        run = [r for r in group if not r["mujoco_settle_dropped"]]
        both = [r for r in run if r["mujoco_drop_rad"] is not None and r["model_loss_rad"] is not None]
        err = np.array([r["model_loss_rad"] - r["mujoco_drop_rad"] for r in both])
        out.append(
            {
                "hand": hand,
                "gravity": gravity,
                "condim": condim,
                "n": len(both),
                "mean_error_rad": float(err.mean()) if len(err) else None,
                "mean_abs_error_rad": float(np.abs(err).mean()) if len(err) else None,
                "model_held": sum(1 for r in run if r["model_loss_rad"] is None and r["mujoco_drop_rad"] is not None),
                "not_run": len(group) - len(run),
            }
        )
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "out" / "sim")
    parser.add_argument("--quick", action="store_true", help="one sweep per hand, condim 6, gravity on (smoke run)")
    parser.add_argument("--json", action="store_true", help="print the rows as JSON on the last line")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    from graspopt.sim.model import SimSettings
    from graspopt.sim.nfinger import joint_drop, model_loss, urdf_joint_drop

    t0 = time.perf_counter()
    condims = (6,) if args.quick else (3, 4, 6)
    gravities = (True,) if args.quick else (True, False)
    rows: list[dict] = []

    def add(label, fingers, sweep, hand, mu, r, mass, condim):  # noqa: ANN001, ANN202
        drop = sweep.angle if sweep.dropped else None
        rows.append(
            {
                "hand": label,
                "fingers": list(fingers),
                "sweep": f"{sweep.finger} joint {sweep.joint + 1} {'+' if sweep.direction > 0 else '-'}",
                "material": sweep.material,
                "condim": condim,
                "gravity": sweep.gravity,
                "mujoco_dropped": sweep.dropped,
                "mujoco_settle_dropped": sweep.settle_dropped,
                "mujoco_drop_rad": drop,
                "mujoco_reached_rad": sweep.angle,
                "model_loss_rad": model_loss(hand, sweep, mu, r, mass, tolerance=_TOL),
                "model_loss_measured_q_rad": model_loss(hand, sweep, mu, r, mass, measured=True, tolerance=_TOL),
                "steps": len(sweep.changes),
            }
        )

    generated = HandParameters(name="ring3", n_fingers=3)
    for material, finger, joint, direction in GENERATED[:1] if args.quick else GENERATED:
        c = resolve_contact(material)
        for condim in condims:
            for gravity in gravities:
                hand, sw = joint_drop(
                    generated,
                    material,
                    finger=finger,
                    joint=joint,
                    direction=direction,
                    settings=SimSettings(condim=condim),
                    gravity=gravity,
                )
                add(
                    "generated 3-finger",
                    ("A", "B", "C"),
                    sw,
                    hand,
                    c.friction_coefficient,
                    c.clearance_radius,
                    object_mass(Sphere()),
                    condim,
                )
    allegro = load_hand("allegro-right")
    c = resolve_contact(MATERIAL, fingertip_radius=allegro.finger("index").tip_radius)
    grasps = {}
    start = None
    for case in ("tripod",) if args.quick else ("tripod", "four"):
        fingers = CASES[case]
        found = allegro_grasps(allegro, fingers, args.quick, start)
        if not found:
            print(f"Allegro {case}: no grasp found by the procedure of the docstring")
            continue
        g = found[0]
        start = {**g, "name": f"{case} grasp"}
        obj = Sphere(diameter=SPHERE.diameter, com=g["centre"])
        grip, held = settling_grip(allegro, g, obj, condim=6)
        grasps[case] = {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in g.items()}
        grasps[case].update(grip_force=grip, settles=held)
        settings = {cd: SimSettings(condim=cd, object_mass=object_mass(obj), grip_force=grip) for cd in condims}
        for finger, joint, direction in ALLEGRO[:1] if args.quick else ALLEGRO:
            for condim in condims:
                for gravity in gravities:
                    sw = urdf_joint_drop(
                        allegro,
                        g["q"],
                        obj,
                        MATERIAL,
                        fingers,
                        finger=finger,
                        joint=joint,
                        direction=direction,
                        settings=settings[condim],
                        gravity=gravity,
                    )
                    add(
                        f"Allegro {case}",
                        fingers,
                        sw,
                        allegro,
                        c.friction_coefficient,
                        c.clearance_radius,
                        object_mass(obj),
                        condim,
                    )
    print("Allegro grasps (60 mm sphere, ecoflex-00-30): pinch synthesised, other fingers placed on the sphere")
    print(
        table(
            [
                "case",
                "from",
                "seed",
                "centre [mm]",
                "model margin, no load [deg]",
                "model margin, gravity [deg]",
                "design grip [N]",
                "MuJoCo settles",
            ],
            [
                [
                    k,
                    g["pinch"],
                    g["seed"],
                    " ".join(f"{1e3 * x:.1f}" for x in g["centre"]),
                    f"{math.degrees(g['margin_no_load_rad']):.1f}",
                    f"{math.degrees(g['margin_gravity_rad']):.1f}",
                    "2.18 (default)" if g["grip_force"] is None else f"{g['grip_force']:g}",
                    "yes" if g["settles"] else "no",
                ]
                for k, g in grasps.items()
            ],
        )
    )
    print("Joint change [deg] where MuJoCo drops the sphere and where the n-finger model loses equilibrium")
    print("(gravity off: model without a load; gravity on: model against the weight at MuJoCo's measured grip)")
    table_rows = []
    for row in rows:
        drop = row["mujoco_drop_rad"]
        if row["mujoco_settle_dropped"]:
            mj = "dropped settling"
        elif drop is None:
            mj = f"held to limit ({math.degrees(row['mujoco_reached_rad']):.1f})"
        else:
            mj = f"{math.degrees(drop):.1f}"
        model = (
            ("not run", "", "not run", "")
            if row["mujoco_settle_dropped"]
            else (
                _fmt(row["model_loss_rad"]),
                _err(row["model_loss_rad"], drop),
                _fmt(row["model_loss_measured_q_rad"]),
                _err(row["model_loss_measured_q_rad"], drop),
            )
        )
        table_rows.append(
            [
                row["hand"],
                row["sweep"],
                row["material"],
                row["condim"],
                "on" if row["gravity"] else "off",
                mj,
                *model,
            ]
        )
    print(
        table(
            [
                "hand",
                "joint swept",
                "material",
                "condim",
                "gravity",
                "MuJoCo drop",
                "model, commanded q",
                "error",
                "model, reached q",
                "error",
            ],
            table_rows,
        )
    )
    summary = summarise(rows)
    print("Per hand, gravity and condim: mean model error where both lose, in deg (n); model held to MuJoCo's drop")
    print(
        table(
            ["hand", "gravity", "condim", "mean error", "mean |error|", "n", "model held to the drop", "not run"],
            [
                [
                    s["hand"],
                    "on" if s["gravity"] else "off",
                    s["condim"],
                    "" if s["n"] == 0 else f"{math.degrees(s['mean_error_rad']):+.1f}",
                    "" if s["n"] == 0 else f"{math.degrees(s['mean_abs_error_rad']):.1f}",
                    s["n"],
                    s["model_held"],
                    s["not_run"],
                ]
                for s in summary
            ],
        )
    )
    with open(args.out / "allegro_sweeps.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        keys = [k for k in rows[0] if k != "fingers"] if rows else []
        w.writerow(keys)
        w.writerows([[row[k] for k in keys] for row in rows])
    seconds = time.perf_counter() - t0
    print(f"wrote {args.out / 'allegro_sweeps.csv'}; {seconds:.1f} s")
    if args.json:
        print(json.dumps({"rows": rows, "summary": summary, "grasps": grasps, "seconds": seconds}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
