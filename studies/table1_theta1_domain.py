"""Tables I and II: the θ1 domain per fingertip material, by formula and by continuation.

For each material, at the paper's start on the prototype (70 mm sphere, distal phalanges
parallel, COM between the fingertips), finger A's θ1 domain:

- the paper's Table I (numerical) and Table II (experimental, mean of 5 trials), in degrees;
- ours, analytic (the paper's formula, :func:`graspopt.planning.domain.analytic_domain`): main and sub;
- ours, by continuation (:func:`graspopt.planning.continuation.continuation_domain`): main and sub;
- the continuation on a hand variant whose finger bases stand under the contacts (yaw axis
  through the contact: no sideways travel), where the formula's assumption holds;
- μ calibrated to Table II by continuation (:func:`graspopt.planning.calibration.calibrate_friction`)
  and the domain it then predicts, beside the μ fitted to Table I by the formula.

Semantics: Table I/II and "main" are the range keeping *some* equilibrium (the object has
not dropped); "sub" keeps the *initial* grasp equilibrium. Our μ were fitted to Table I with
the formula (materials.py), so the analytic main column reproduces Table I by construction.

    python studies/table1_theta1_domain.py --out out/table1 [--json] [--no-calibration]
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path

from graspopt.contact.materials import TABLE_I_THETA1_DOMAIN_DEG, TABLE_II_THETA1_DOMAIN_DEG, materials, resolve_contact
from graspopt.errors import InvalidInput
from graspopt.interface.progress import progress_bar
from graspopt.model.generator import PROTOTYPE
from graspopt.model.hand import load_hand
from graspopt.model.objects import Sphere
from graspopt.planning.calibration import calibrate_friction, half_width
from graspopt.planning.continuation import continuation_domain
from graspopt.planning.domain import analytic_domain
from graspopt.planning.start import initial_grasp
from graspopt.units import table


def _deg(r: tuple[float, float] | None) -> list[float]:
    return [math.degrees(r[0]), math.degrees(r[1])] if r else [math.nan, math.nan]


def _fmt(r: list[float]) -> str:
    return f"[{r[0]:+.2f}, {r[1]:+.2f}]"


def run(names: list[str], calibrate: bool, tolerance_deg: float, show_progress: bool = True) -> list[dict]:
    hand = load_hand("prototype")
    grasp = initial_grasp(hand, Sphere(diameter=0.070))
    # The formula's assumption made exact: each yaw axis through its contact (bases 70 mm apart).
    on_axis = load_hand(PROTOTYPE.with_(base_radius=0.035, name="on_axis_variant"))
    grasp_axis = initial_grasp(on_axis, Sphere(diameter=0.070))
    tol = math.radians(tolerance_deg)
    rows = []
    tick = progress_bar(len(names), "materials", enabled=show_progress)
    for name in names:
        contact = resolve_contact(name)
        a = analytic_domain(hand, grasp, contact, "A")
        c = continuation_domain(hand, grasp, contact, "A", tolerance=tol)
        ax_a = analytic_domain(on_axis, grasp_axis, contact, "A")
        ax_c = continuation_domain(on_axis, grasp_axis, contact, "A", tolerance=tol)
        row = {
            "material": name,
            "mu": contact.friction_coefficient,
            "lambda_deg": math.degrees(contact.friction_angle),
            "r_mm": 1e3 * contact.clearance_radius,
            "paper_table1_deg": list(TABLE_I_THETA1_DOMAIN_DEG[name]),
            "paper_table2_deg": list(TABLE_II_THETA1_DOMAIN_DEG[name]),
            "analytic_main_deg": _deg(a.main),
            "analytic_sub_deg": _deg(a.sub),
            "continuation_main_deg": _deg(c.main),
            "continuation_sub_deg": _deg(c.sub),
            "continuation_ends": [b.reason for b in c.main_ends],
            "on_axis_analytic_main_deg": _deg(ax_a.main),
            "on_axis_continuation_main_deg": _deg(ax_c.main),
            "on_axis_analytic_sub_deg": _deg(ax_a.sub),
            "on_axis_continuation_sub_deg": _deg(ax_c.sub),
        }
        if calibrate:
            measured = tuple(math.radians(v) for v in TABLE_II_THETA1_DOMAIN_DEG[name])
            by_formula = calibrate_friction(hand, grasp, contact, measured, method="analytic", tolerance=tol)
            row["mu_formula_table2"] = by_formula.friction_coefficient
            row["continuation_main_at_formula_table2_mu_deg"] = _deg(
                continuation_domain(hand, grasp, by_formula.contact, "A", tolerance=tol, include_sub=False).main
            )
            try:
                cal = calibrate_friction(hand, grasp, contact, measured, method="continuation", tolerance=tol)
            except InvalidInput as exc:  # the measurement lies beyond what any mu gives
                row["mu_calibrated_to_table2"] = None
                row["calibration_note"] = str(exc)
            else:
                row["mu_calibrated_to_table2"] = cal.friction_coefficient
                row["continuation_half_width_at_calibrated_mu_deg"] = math.degrees(cal.predicted_half_width)
                row["analytic_main_at_calibrated_mu_deg"] = _deg(analytic_domain(hand, grasp, cal.contact, "A").main)
        rows.append(row)
        tick()
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/table1", help="folder for the CSV and the markdown table")
    parser.add_argument("--material", nargs="+", default=[m.name for m in materials()][:3])
    parser.add_argument("--tolerance", type=float, default=0.01, help="bisection tolerance [deg] (default 0.01)")
    parser.add_argument("--no-calibration", action="store_true", help="skip the μ calibration to Table II")
    parser.add_argument("--json", action="store_true", help="print the rows as JSON on the last line")
    args = parser.parse_args(argv)
    rows = run(args.material, not args.no_calibration, args.tolerance, show_progress=not args.json)

    headers = [
        "material",
        "mu",
        "paper Table I",
        "paper Table II",
        "analytic main",
        "analytic sub",
        "continuation main",
        "continuation sub",
        "on-axis: analytic / continuation main",
    ]
    body = [
        [
            r["material"],
            f"{r['mu']:.4f}",
            _fmt(r["paper_table1_deg"]),
            _fmt(r["paper_table2_deg"]),
            _fmt(r["analytic_main_deg"]),
            _fmt(r["analytic_sub_deg"]),
            _fmt(r["continuation_main_deg"]),
            _fmt(r["continuation_sub_deg"]),
            f"{half_width(r['on_axis_analytic_main_deg']):.2f} / {half_width(r['on_axis_continuation_main_deg']):.2f}",
        ]
        for r in rows
    ]
    text = "θ1 domain of finger A [deg] (mu fitted to Table I with the formula)\n\n" + table(headers, body)
    if "mu_calibrated_to_table2" in rows[0]:
        cal = []
        for r in rows:
            ok = r["mu_calibrated_to_table2"] is not None
            cal.append(
                [
                    r["material"],
                    f"{r['mu']:.4f}",
                    f"{r['mu_calibrated_to_table2']:.4f}" if ok else "none",
                    f"{half_width(r['paper_table2_deg']):.2f}",
                    f"{r['continuation_half_width_at_calibrated_mu_deg']:.2f}" if ok else "-",
                    _fmt(r["analytic_main_at_calibrated_mu_deg"]) if ok else "-",
                    _fmt(r["paper_table1_deg"]),
                ]
            )
        text += "\n\nmu calibrated to Table II with the formula (graspopt.calibrate_friction)\n\n" + table(
            [
                "material",
                "mu (Table I, formula)",
                "mu (Table II, formula)",
                "paper Table II",
                "continuation main at that mu",
            ],
            [
                [
                    r["material"],
                    f"{r['mu']:.4f}",
                    f"{r['mu_formula_table2']:.4f}",
                    _fmt(r["paper_table2_deg"]),
                    _fmt(r["continuation_main_at_formula_table2_mu_deg"]),
                ]
                for r in rows
            ],
        )
        text += "\n\nmu calibrated to Table II by continuation\n\n" + table(
            [
                "material",
                "mu (Table I, formula)",
                "mu (Table II, continuation)",
                "Table II half-width",
                "continuation at calibrated mu",
                "formula at calibrated mu",
                "paper Table I",
            ],
            cal,
        )
        notes = [f"- {r['material']}: {r['calibration_note']}" for r in rows if r.get("calibration_note")]
        if notes:
            text += "\n\n" + "\n".join(notes)
    ceiling = math.degrees(math.asin(0.035 / PROTOTYPE.base_radius))
    text += (
        f"\n\nGeometry: finger A's plane, turned by θ1 about A's yaw axis {1e3 * PROTOTYPE.base_radius:.0f} mm from "
        f"the sphere's centre, misses the 35 mm-radius sphere beyond asin(35/{1e3 * PROTOTYPE.base_radius:.0f}) = "
        f"{ceiling:.2f} deg: no contact on the object exists there, whatever mu."
    )
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "table1.md").write_text(text + "\n")
    with open(out / "table1.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        keys = [k for k in rows[0] if k != "continuation_ends"]
        w.writerow(keys)
        for r in rows:
            w.writerow([json.dumps(r[k]) if isinstance(r[k], list) else r[k] for k in keys])
    print(text)
    if args.json:
        print(json.dumps({"rows": rows}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
