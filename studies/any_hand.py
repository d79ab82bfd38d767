"""Study: any hand — a synthesised grasp and ten small motions, each checked by Pinocchio FK.

Per hand: ``graspopt.synthesize_grasp`` (success, wall time, margin, the pair chosen), then ten
motions of the grasped object planned with ``graspopt.plan`` (default redundancy "auto",
adaptive steps): ±5 mm along x, y and z, and ±5° about the two axes perpendicular to the line
through the contacts (two point contacts cannot impose a turn about that line). A motion
*completes* when the plan reaches the end and every step passes three checks made here with
Pinocchio and the 16-line test, not with the planner's own numbers:

- FK of the step's joints puts every contact on the moved object: within 1e-6 m of the initial
  contact carried by the object's rigid motion;
- every joint within its limits (1e-9 rad);
- the grasp holds: :func:`graspopt.equilibrium` at the step's joints.

Beside the raw completion, each motion says whether it is *structurally possible*: no grasping
finger is proved unable to follow it by the first-order test of :mod:`graspopt.planning.stops`
(a contact Jacobian of rank < 3 by structure whose range misses > 0.1 % of the contact velocity
the motion asks, at the grasp). Per hand the study gives the count and the completion among
those; the raw rate is the goal's.

A cube grasp on spherical fingertips carries its contacts placed on the tip spheres
(:mod:`graspopt.model.placed`): the checks run Pinocchio FK of ``grasp.hand``, whose contact
frames are those points.

Goals (issue 10 §4): a grasp on every hand; >= 80 % of the motions complete on each; synthesis
<= 2 s per grasp (wall time on a shared machine; the time of one Pinocchio FK pass is printed
as the same-process baseline).

    python studies/any_hand.py [--json] [--hands NAME ...] [--motions N]
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

import graspopt as go
from graspopt.model.generator import HandParameters
from graspopt.planning.stops import first_order_gap, impossible_fingers
from graspopt.units import table

MATERIAL = "ecoflex-00-30"
STEP = 0.005  # [m] the translations
TURN = math.radians(5.0)  # [rad] the rotations
CONTACT_TOL = 1e-6  # [m]

REPO = Path(__file__).resolve().parents[1]
DATA = REPO / "tests" / "data"  # third-party URDFs vendored with their licences
_L4 = HandParameters().l4

#: The hands: name -> (load_hand source, load_hand keywords, object). Generated hands cover a
#: wrist to lock, a mimic-coupled distal joint, three-joint fingers, a thumb opposing two fingers,
#: a tip on the joint with an offset and axes rounded to 4 decimals (issue 10 §4); five rows
#: are three- and four-finger grasps (:data:`FINGERS`): the Allegro's tripod and all four
#: fingers, a generated thumb opposing three fingers, and two sets whose pairs do not hold.
HANDS = {
    "prototype": ("prototype", {}, go.Sphere(diameter=0.060)),
    "allegro-right": ("allegro-right", {}, go.Sphere(diameter=0.060)),
    "allegro-left": ("allegro-left", {}, go.Sphere(diameter=0.060)),
    "allegro-right-cube": ("allegro-right", {}, go.Cube(size=0.050)),
    "generated-3": (HandParameters(name="three", n_fingers=3), {}, go.Sphere(diameter=0.060)),
    "generated-long": (
        HandParameters(name="long", base_radius=0.09, l2=0.06, l3=0.05, l4=0.035),
        {},
        go.Sphere(diameter=0.070),
    ),
    "gen-wrist": (HandParameters(name="wrist", wrist=True), {"lock": ["wrist"]}, go.Sphere(diameter=0.060)),
    # The distal joint flexes with the middle one (q4 = -q3: this generator's joint 4 flexes by
    # negative turns, joint 3 by positive ones, as a tendon-coupled finger does). Until round 4 the
    # row used +1, which couples an *extension*: the loader narrows joint 3 to [-20, 20] deg so that
    # q4 = q3 stays in [-120, 20] deg, every grasp held the fingers at 98.5 % of their stretch and
    # 4/10 motions completed (-1: 5 mm room, conditioning 0.629 against 0.172, 10/10).
    "gen-mimic": (HandParameters(name="mimic", mimic_distal=-1.0), {}, go.Sphere(diameter=0.060)),
    "gen-3-joint": (HandParameters(name="three_joint", finger_joints=3), {}, go.Sphere(diameter=0.060)),
    # three joints with the yaw kept: yaw and two distal flexions, the first flexion (joint 2) fixed
    # at 0. Measured (60 mm sphere): fixing joint 2 keeps 5 mm room, 10/10; joint 3, no room, 7/10;
    # joint 4 (a straight distal), 0/10: the pad normal then stands across the straight 70 mm of
    # L3 + L4, and facing the sphere holds both fingers at 97.6 % of their stretch (40 / 80 mm: 4, 6).
    "gen-3-joint-yaw": (
        HandParameters(name="three_joint_yaw", finger_joints=3, fixed_joint=2),
        {},
        go.Sphere(diameter=0.060),
    ),
    "gen-thumb": (HandParameters(name="thumb", n_fingers=3, thumb=True), {}, go.Sphere(diameter=0.060)),
    "gen-tip-on-joint": (
        HandParameters(name="tip_on_joint", tip_on_joint=True),
        {"tips": {f: (f"{f}_link4", (0.0, 0.0, _L4)) for f in "AB"}},
        go.Sphere(diameter=0.060),
    ),
    "gen-rounded": (HandParameters(name="rounded", angle_decimals=4), {}, go.Sphere(diameter=0.060)),
    "dexmate-f5d6": (DATA / "dexmate_f5d6" / "f5d6_right.urdf", {}, go.Sphere(diameter=0.050)),
    "trifinger-pro": (
        DATA / "trifinger_pro" / "trifingerpro.urdf",
        {"tips": {f"f{k}": f"finger_tip_link_{k}" for k in (0, 120, 240)}},
        go.Sphere(diameter=0.060),
    ),
    "allegro-tripod": ("allegro-right", {}, go.Sphere(diameter=0.060)),
    "allegro-four": ("allegro-right", {}, go.Sphere(diameter=0.060)),
    "gen-thumb-three": (HandParameters(name="thumb_three", n_fingers=4, thumb=True), {}, go.Sphere(diameter=0.060)),
    # sets that hold where no pair of their fingers does (issue 10 §3: the CasADi step's n-finger rows)
    "allegro-set-only": ("allegro-right", {}, go.Sphere(diameter=0.060)),
    "trifinger-tripod": (
        DATA / "trifinger_pro" / "trifingerpro.urdf",
        {"tips": {f"f{k}": f"finger_tip_link_{k}" for k in (0, 120, 240)}},
        go.Sphere(diameter=0.060),
    ),
}

#: The LEAP Hand's contact points (tests/data/leap_hand): link plus offset [m] in the distal body's
#: frame, the centroid of the fingertip mesh where MuJoCo places it (its geom frame: ``geom_pos``
#: of mf_tip, rf_tip, th_tip; tests/model/test_leap.py recomputes them). The index is left out:
#: its tip geom in this file carries ``pos="0 0 -0.018"``, which puts the pad 18 mm to the side
#: of its distal link, where the middle and ring tips (no pos) sit on theirs.
LEAP_TIPS = {
    "middle": ("mf_ds", (-0.0012969, -0.0335524, 0.01452066)),
    "ring": ("rf_ds", (-0.0012969, -0.0335524, 0.01452066)),
    "thumb": ("th_ds", (-0.00127744, -0.04556194, -0.01447741)),
}
HANDS["leap-right"] = (
    DATA / "leap_hand" / "right_hand.xml",
    {"lock": ["palm_free"], "tips": LEAP_TIPS},
    go.Sphere(diameter=0.060),
)

#: The rows that name their fingers (three and four: issue 10 §2); every other row lets the
#: synthesis choose (``fingers=None``).
FINGERS = {
    "allegro-tripod": ("index", "middle", "thumb"),
    "allegro-four": ("index", "middle", "ring", "thumb"),
    "gen-thumb-three": ("A", "B", "C", "D"),
    "allegro-set-only": ("index", "ring", "thumb"),
    "trifinger-tripod": ("f0", "f120", "f240"),
}

#: Further synthesis keywords of a row. The TriFinger tripod's grasp sits on the margin's floor
#: (0.01°) by default, and a 1 mm move then loses it; 3° is the least margin asked here.
SYNTHESIS = {"trifinger-tripod": {"min_margin": math.radians(3.0)}}


def motions(grasp: go.Grasp) -> list[tuple[str, go.Displacement]]:
    """The ten motions of the study for a grasp."""
    a, b = (grasp.contacts[f] for f in grasp.fingers[:2])
    line = (b - a) / np.linalg.norm(b - a)
    helper = np.eye(3)[int(np.argmin(np.abs(line)))]
    p1 = np.cross(line, helper)
    p1 /= np.linalg.norm(p1)
    p2 = np.cross(line, p1)
    out = []
    for i, axis in enumerate("xyz"):
        for sign in (1, -1):
            out.append(
                (f"{'+' if sign > 0 else '-'}{axis} 5 mm", go.Displacement(translation=sign * STEP * np.eye(3)[i]))
            )
    for name, axis in (("p1", p1), ("p2", p2)):
        for sign in (1, -1):
            out.append(
                (f"{'+' if sign > 0 else '-'}5 deg about {name}", go.Displacement(rotation_vector=sign * TURN * axis))
            )
    return out


def check(hand: go.Hand, grasp: go.Grasp, disp: go.Displacement, p: go.Plan) -> tuple[bool, float, str]:
    """Whether every step passes the FK, limit and equilibrium checks; the largest contact error;
    the first check that failed ("" if none)."""
    data = hand.model.createData()
    worst = 0.0
    failing = []
    for s in p.steps:
        pin.framesForwardKinematics(hand.model, data, s.q)
        step = disp.fraction(s.fraction)
        for f in grasp.fingers:
            target = step.apply(grasp.contacts[f], grasp.com)
            err = float(np.linalg.norm(data.oMf[hand.finger(f).contact_frame_id].translation - target))
            worst = max(worst, err)
            if err > CONTACT_TOL:
                failing.append("contact")
        if not np.all((s.q >= hand.lower - 1e-9) & (s.q <= hand.upper + 1e-9)):
            failing.append("limits")
        if not go.equilibrium(hand, s.q, MATERIAL, fingers=grasp.fingers).holds:
            failing.append("equilibrium")
    return not failing, worst, (failing[0] if failing else "")


def run(names: list[str], n_motions: int) -> dict:
    """Run the study on the named hands (the first ``n_motions`` motions each)."""
    rows = []
    for name in names:
        source, keywords, obj = HANDS[name]
        try:
            hand = go.load_hand(source, **keywords)
        except go.GraspoptError as exc:
            rows.append({"hand": name, "object": obj.label, "synthesis": {"ok": False, "reason": f"load: {exc}"}})
            continue
        t0, c0 = time.perf_counter(), time.process_time()
        try:
            grasp = go.synthesize_grasp(hand, obj, MATERIAL, fingers=FINGERS.get(name), **SYNTHESIS.get(name, {}))
        except go.GraspoptError as exc:
            rows.append({"hand": name, "object": obj.label, "synthesis": {"ok": False, "reason": str(exc)}})
            continue
        seconds, cpu = time.perf_counter() - t0, time.process_time() - c0
        rep = grasp.synthesis
        results = []
        for label, disp in motions(grasp)[:n_motions]:
            t1 = time.perf_counter()
            p = go.plan(hand, grasp, disp, MATERIAL)
            checked, worst, failing = check(grasp.hand, grasp, disp, p)  # the grasp's contact frames
            stopped = p.stopped_because if not p.ok else (None if checked else f"check: {failing}")
            blocked = impossible_fingers(first_order_gap(grasp.hand, grasp, disp, grasp.q, grasp.com))
            results.append(
                {
                    "motion": label,
                    "completes": bool(p.ok and checked),
                    "structurally_possible": not blocked,
                    "blocked_fingers": blocked,
                    "status": p.status,
                    "fraction_reached": p.fraction_reached,
                    "steps": len(p.steps),
                    "min_beta_change_steps": sum(s.redundancy == "min-beta-change" for s in p.steps),
                    "max_beta_error": max((abs(v) for s in p.steps for v in s.beta_error.values()), default=0.0),
                    "max_contact_error": worst,
                    "min_margin": min((float(s.equilibrium.margin) for s in p.steps), default=float("nan")),
                    "seconds": time.perf_counter() - t1,
                    "reason": p.reason,
                    "stopped_because": stopped,
                    "failed_attempts": p.failed_attempts,
                }
            )
        done = sum(r["completes"] for r in results)
        possible = [r for r in results if r["structurally_possible"]]
        rows.append(
            {
                "hand": name,
                "object": obj.label,
                "synthesis": {
                    "ok": True,
                    "seconds": seconds,
                    "cpu_seconds": cpu,
                    "room": rep.room,
                    "fingers": list(rep.fingers),
                    "margin": rep.margin,
                    "confirmed": bool(
                        go.equilibrium(grasp.hand, grasp.q, MATERIAL, fingers=grasp.fingers).margin
                        >= rep.margin - 1e-12
                    ),
                    "measure": rep.measure,
                    "why": rep.why,
                    # the best pair of the grasp's fingers on its own (< 0: only the set holds)
                    "best_pair_margin": max(
                        float(go.equilibrium(grasp.hand, grasp.q, MATERIAL, fingers=pair).margin)
                        for pair in itertools.combinations(grasp.fingers, 2)
                    ),
                },
                "motions": results,
                "completion_rate": done / len(results) if results else 0.0,
                "structurally_possible": len(possible),
                "completion_rate_of_possible": (
                    sum(r["completes"] for r in possible) / len(possible) if possible else None
                ),
            }
        )
    total = [r for row in rows for r in row.get("motions", [])]
    model = go.load_hand("prototype").model
    data = model.createData()
    q = pin.neutral(model)
    t0 = time.perf_counter()
    for _ in range(1000):
        pin.framesForwardKinematics(model, data, q)
    fk_us = (time.perf_counter() - t0) * 1e3
    return {
        "material": MATERIAL,
        "hands": rows,
        "overall_completion_rate": sum(r["completes"] for r in total) / len(total) if total else 0.0,
        "overall_completion_rate_of_possible": (
            sum(r["completes"] for r in possible) / len(possible)
            if (possible := [r for r in total if r["structurally_possible"]])
            else None
        ),
        "baseline_fk_us": fk_us,
    }


def stops(results: list[dict]) -> str:
    """The incomplete motions grouped by why they stopped: ``cause: motion, motion; ...``."""
    by: dict[str, list[str]] = {}
    for r in results:
        if not r["completes"]:
            by.setdefault(r["stopped_because"] or r["status"], []).append(r["motion"].replace(" 5 mm", ""))
    return "; ".join(f"{cause}: {', '.join(m)}" for cause, m in by.items()) or "-"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--hands", nargs="+", default=list(HANDS), choices=list(HANDS))
    parser.add_argument("--motions", type=int, default=10, help="motions per hand (the first N of the ten)")
    args = parser.parse_args(argv)
    out = run(args.hands, args.motions)
    if args.json:
        print(json.dumps(out))
        return 0
    rows = []
    for h in out["hands"]:
        syn = h["synthesis"]
        if not syn["ok"]:
            rows.append([h["hand"], h["object"], "no", "-", "-", "-", "-", "-", "-", syn["reason"][:60]])
            continue
        done = sum(r["completes"] for r in h["motions"])
        rows.append(
            [
                h["hand"],
                h["object"],
                "+".join(syn["fingers"]) + (" (room)" if syn["room"] > 0 else " (no room)"),
                f"{syn['seconds']:.2f} / {syn['cpu_seconds']:.2f}",
                f"{math.degrees(syn['margin']):.1f}",
                f"{done}/{len(h['motions'])}",
                f"{100 * h['completion_rate']:.0f} %",
                f"{h['structurally_possible']}/{len(h['motions'])}",
                "-" if h["completion_rate_of_possible"] is None else f"{100 * h['completion_rate_of_possible']:.0f} %",
                stops(h["motions"]),
            ]
        )
    print(
        table(
            [
                "hand",
                "object",
                "grasp",
                "synthesis wall / cpu [s]",
                "margin [deg]",
                "done",
                "rate",
                "possible",
                "rate of possible",
                "stopped because",
            ],
            rows,
        )
    )
    of_possible = out["overall_completion_rate_of_possible"]
    print(
        f"\noverall completion: {100 * out['overall_completion_rate']:.0f} %, of the structurally possible "
        f"motions: {'-' if of_possible is None else f'{100 * of_possible:.0f} %'}  "
        f"(baseline: 1 FK pass {out['baseline_fk_us']:.1f} us)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
