"""The 16-line test against MuJoCo on seeded random tangent grasps of the prototype.

``--n`` random grasps per material (graspopt.sim.agreement.random_case: the sphere moved by up
to ±30 mm per axis, both finger planes turned to contain it, each pad tilted by up to ±60° and
tangent to the sphere; seeds 50 000 + k, used by no other study). For each: the model's
verdict (the 16-line test: some line in both double-sided cones, with the material's μ and
clearance r) against MuJoCo without gravity (escaped = the sphere left its place by 1 mm
within a 1 s hold). Printed: the confusion table and agreement per material, and every
disagreement with its margin (how far the best line is from a cone edge): a disagreement at a
small margin is the model's boundary against the pad's, one at a large margin a real miss.

Pad variants (``--pad``, graspopt.sim.clearance_pad), every one on the same seeded grasps:
MuJoCo's capsule pad welded to the distal link (graspopt.sim.model), the translational
clearance pad (two tangential slides limited to ±r, Mindlin springs) and the angular one (a
spherical pad on a ball joint of range r/R at its centre). A clearance pad's escape threshold
is 1 mm + r (its joint's travel).

    python studies/sim_agreement.py [--n 200] [--material ...] [--pad ...] [--json]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

from graspopt.contact.materials import materials
from graspopt.model.hand import load_hand
from graspopt.sim.agreement import random_case
from graspopt.sim.clearance_pad import PAD_VARIANTS
from graspopt.units import table

#: A disagreement whose |margin| is below this is at the model's boundary [deg] (our choice:
#: the clearance's own angular width at the paper's start, atan(2r/d) ≈ 3.5–7°, halved).
BOUNDARY_DEG = 2.0
#: List the disagreements one by one up to this many per variant (beyond, the margins' range).
MAX_LISTED = 40


def _report(pad: str, cases: list, args: argparse.Namespace) -> dict:
    """Print the confusion table and the disagreements of one pad variant; its summary."""
    body, summary = [], {"materials": {}}
    for m in [*args.material, "all"]:
        cs = [c for c in cases if m in ("all", c.material)]
        tp = sum(c.predicted_holds and not c.escaped for c in cs)
        fn = sum(c.predicted_holds and c.escaped for c in cs)
        fp = sum(not c.predicted_holds and not c.escaped for c in cs)
        tn = sum(not c.predicted_holds and c.escaped for c in cs)
        rate = (tp + tn) / len(cs)
        body.append([m, len(cs), tp, fn, fp, tn, f"{100 * rate:.1f}"])
        summary["materials"][m] = {
            "n": len(cs),
            "holds_stayed": tp,
            "holds_escaped": fn,
            "fails_stayed": fp,
            "fails_escaped": tn,
            "agreement": rate,
        }
    print(f"\n16-line test vs MuJoCo ({pad} pad, no gravity), {args.n} seeded random tangent grasps per material")
    print(
        table(
            ["material", "n", "holds/stayed", "holds/ESCAPED", "fails/STAYED", "fails/escaped", "agreement [%]"],
            body,
        )
    )
    wrong = [c for c in cases if not c.agrees]
    boundary = [c for c in wrong if abs(math.degrees(c.margin)) < BOUNDARY_DEG]
    rows = [
        [
            c.material,
            c.seed,
            "holds" if c.predicted_holds else "fails",
            "escaped" if c.escaped else "stayed",
            f"{math.degrees(c.margin):+.2f}",
            " / ".join(f"{math.degrees(t):.1f}" for t in c.tilts),
            " / ".join(f"{1e3 * v:.1f}" for v in c.offset),
            "holds" if c.holds_without_clearance else "fails",
        ]
        for c in wrong
    ]
    if rows and len(rows) <= MAX_LISTED:
        print("\ndisagreements (margin: the best line's distance from a cone edge, + inside)")
        headers = ["material", "seed", "model", "MuJoCo", "margin [deg]", "tilts ψA / ψB [deg]", "offset [mm]"]
        print(table([*headers, "model with r = 0"], rows))
    margins = sorted(math.degrees(c.margin) for c in wrong)
    print(
        f"\n{len(wrong)} disagreements ({sum(c.predicted_holds for c in wrong)} holds/escaped, "
        f"{sum(not c.predicted_holds for c in wrong)} fails/stayed), {len(boundary)} within ±{BOUNDARY_DEG:g}° "
        f"of the model's boundary; margins {margins[0] if margins else 0:+.2f} .. {margins[-1] if margins else 0:+.2f}°"
        f" (redraws of unreachable grasps: {sum(c.redraws for c in cases)})"
    )
    by_clearance = [c for c in wrong if c.predicted_holds and not c.holds_without_clearance]
    rigid = [c for c in wrong if c.predicted_holds and c.holds_without_clearance]
    worst = max((abs(math.degrees(c.margin)) for c in rigid), default=0.0)
    print(
        f"{len(by_clearance)} of them hold only through the clearance (the model with r = 0 fails); "
        f"{len(rigid)} hold by the rigid Coulomb test too, up to {worst:.2f}° inside the cone edge"
    )
    summary["disagreements"] = len(wrong)
    summary["held_only_by_clearance"] = len(by_clearance)
    summary["at_boundary"] = len(boundary)
    summary["disagreement_margins_deg"] = [math.degrees(c.margin) for c in wrong]
    return summary


def readme_table(pads: dict) -> str:
    """The confusion counts of every pad variant and material as one markdown table."""
    head = "| pad | material | n | holds / stayed | holds / escaped | fails / stayed | fails / escaped | agreement |"
    rows = [head, "|---|---|---|---|---|---|---|---|---|"]
    for pad, v in pads.items():
        for m, c in v["materials"].items():
            keys = ("n", "holds_stayed", "holds_escaped", "fails_stayed", "fails_escaped")
            counts = " | ".join(str(c[k]) for k in keys)
            rows.append(f"| {pad} | {m} | {counts} | {100 * c['agreement']:.1f} % |")
    return "\n".join(rows)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=200, help="random grasps per material")
    parser.add_argument("--material", nargs="+", default=[m.name for m in materials()])
    parser.add_argument("--pad", nargs="+", default=list(PAD_VARIANTS), choices=PAD_VARIANTS, help="pad variants")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON on the last line")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    hand = load_hand()
    summary = {"n_per_material": args.n, "pads": {}}
    for pad in args.pad:
        cases = [random_case(50_000 + k, m, hand=hand, pad=pad) for m in args.material for k in range(args.n)]
        summary["pads"][pad] = _report(pad, cases, args)
    # Kept at the top level for the default variant's readers (README, smoke test).
    summary.update(summary["pads"][args.pad[0]])
    summary["pad"] = args.pad[0]
    print("\nall variants (the README's physics-agreement table)")
    print(readme_table(summary["pads"]))
    print(f"\n{time.perf_counter() - t0:.1f} s")
    if args.json:
        print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
