"""Calibration with held-out predictions: fit on some of the paper's numbers, predict the rest.

Each protocol of :data:`graspopt.planning.calibration.PROTOCOLS` fits μ per material (on Table
I with the paper's formula, or on Table II with the continuation) and the prototype's base
distance (the one unpublished dimension that moves the continuation's θ1 domain; link
lengths move it by < 0.01°) on a stated subset of the paper's numbers, and predicts every
other one: Table I (the formula), Table II (the continuation: object held, θ2–θ4 re-solved),
Fig. 9's loss angle (2λ; the paper prints no number, only the plot) and the ordering claims.
The pass criterion (:data:`~graspopt.planning.calibration.PASS_CRITERION`) was fixed before
the first fit. A passing protocol's calibrated hand is built as ``HandParameters(...)``
beside the prototype, which stays as it is (75 mm).

    python studies/calibration.py --out out/calibration [--protocol NAME ...] [--json]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from graspopt.interface.progress import progress_bar
from graspopt.model.generator import PROTOTYPE
from graspopt.planning.calibration import PASS_CRITERION, PROTOCOLS, ProtocolResult, run_protocol
from graspopt.units import table


def _deg(v: tuple[float, float] | None) -> list[float] | None:
    return None if v is None else [math.degrees(v[0]), math.degrees(v[1])]


def to_json(r: ProtocolResult) -> dict:
    """A protocol's result as JSON (degrees and millimetres, as the study's tables)."""
    err = lambda e: None if e is None else math.degrees(e)  # noqa: E731
    res, held = r.residuals(), r.held_out_errors()
    return {
        "protocol": r.protocol.name,
        "description": r.protocol.description,
        "criterion": {"tolerance_deg": math.degrees(r.criterion.tolerance), "reason": r.criterion.reason},
        "passed": r.passed,
        "verdict": r.verdict,
        "folds": [
            {
                "base_fitted_on": list(f.base_fitted_on),
                "base_radius_mm": 1e3 * f.base_radius,
                "mu": dict(f.mu),
                "held_out": list(f.held_out),
                "note": f.note,
            }
            for f in r.folds
        ],
        "predictions": [
            {
                "fold": p.fold,
                "quantity": p.quantity,
                "material": p.material,
                "role": p.role,
                "measured_deg": _deg(p.measured),
                "predicted_deg": _deg(p.predicted),
                "half_width_error_deg": err(p.error),
                "end_errors_deg": _deg(p.end_errors),
                "base_radius_mm": 1e3 * p.base_radius,
            }
            for p in r.predictions
        ],
        "claims": [{"text": c.text, "where": c.where, "role": c.role, "predicted": c.predicted} for c in r.claims],
        "max_abs_residual_deg": max((abs(math.degrees(e)) for e in res), default=None),
        "max_abs_held_out_error_deg": max((abs(math.degrees(e)) for e in held), default=None),
        "calibrated_hand": None
        if r.calibrated is None
        else {"base_radius_mm": 1e3 * r.calibrated.base_radius, "name": r.calibrated.name},
    }


def _fmt(v: list[float] | None) -> str:
    return "-" if v is None else f"±{0.5 * (v[1] - v[0]):.2f}"


def markdown(rows: list[dict]) -> str:
    """The protocols side by side: fitted and held-out numbers in separate columns."""
    out = [f"Pass criterion (fixed before the fit): {PASS_CRITERION.reason}.", ""]
    summary = []
    for r in rows:
        bases = ", ".join(f"{f['base_radius_mm']:.1f}" for f in r["folds"])
        summary.append(
            [
                r["protocol"],
                bases,
                "-" if r["max_abs_residual_deg"] is None else f"{r['max_abs_residual_deg']:.2f}",
                "-" if r["max_abs_held_out_error_deg"] is None else f"{r['max_abs_held_out_error_deg']:.2f}",
                "PASS" if r["passed"] else "fail",
            ]
        )
    out.append(
        table(["protocol", "base distance [mm]", "max |residual| [deg]", "max |held-out error| [deg]", ""], summary)
    )
    for r in rows:
        out += ["", f"**{r['protocol']}**: {r['description']}. {r['verdict']}.", ""]
        body = []
        for p in r["predictions"]:
            if p["quantity"] == "Fig. 9":
                continue
            e = p["half_width_error_deg"]
            fitted, held = ("", "")
            cell = f"{_fmt(p['predicted_deg'])} ({'-' if e is None else f'{e:+.2f}'})"
            if p["role"] == "fitted":
                fitted = cell
            else:
                held = cell
            body.append([p["fold"], p["quantity"], p["material"], _fmt(p["measured_deg"]), fitted, held])
        out.append(table(["fold", "number", "material", "paper", "fitted (residual)", "predicted (error)"], body))
        fig9 = [
            f"{p['material']} {p['predicted_deg'][1]:.1f}"
            for p in r["predictions"]
            if p["quantity"] == "Fig. 9" and p["predicted_deg"] and p["fold"] == 0
        ]
        if fig9:
            out += ["", "Fig. 9 loss angle predicted (2λ) [deg], not printed in the paper: " + ", ".join(fig9) + "."]
        claims = "; ".join(f"{c['text']} ({c['role']}): {c['predicted']}" for c in r["claims"])
        out += ["", f"Claims: {claims}."]
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/calibration", help="folder for calibration.md and calibration.json")
    parser.add_argument("--protocol", nargs="+", default=[p.name for p in PROTOCOLS], help="protocols to run")
    parser.add_argument("--tolerance", type=float, default=0.01, help="continuation tolerance [deg] (default 0.01)")
    parser.add_argument("--resolution", type=float, default=0.1, help="base distance resolution [mm] (default 0.1)")
    parser.add_argument("--json", action="store_true", help="print the results as JSON on the last line")
    args = parser.parse_args(argv)
    chosen = [p for p in PROTOCOLS if p.name in args.protocol]
    if len(chosen) != len(set(args.protocol)):
        parser.error(f"--protocol: expected some of {', '.join(p.name for p in PROTOCOLS)}")
    tick = progress_bar(len(chosen), "protocols", enabled=not args.json)
    rows = []
    for p in chosen:
        rows.append(to_json(run_protocol(p, tolerance=math.radians(args.tolerance), resolution=1e-3 * args.resolution)))
        tick()
    calibrated = next((r["calibrated_hand"] for r in rows if r["passed"] and r["calibrated_hand"]), None)
    summary = {
        "protocols": rows,
        "any_passed": any(r["passed"] for r in rows),
        "prototype_base_radius_mm": 1e3 * PROTOTYPE.base_radius,
        "calibrated_hand": calibrated,
    }
    text = markdown(rows)
    if calibrated:
        text += (
            f"\n\nCalibrated variant: HandParameters(base_radius={calibrated['base_radius_mm'] / 1e3:.4f}) "
            f"({calibrated['base_radius_mm']:.1f} mm; the prototype stays at {1e3 * PROTOTYPE.base_radius:.0f} mm)."
        )
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "calibration.md").write_text(text + "\n")
    (out / "calibration.json").write_text(json.dumps(summary, indent=1) + "\n")
    if args.json:
        print(json.dumps(summary))
    else:
        print(text)
    return 0 if summary["any_passed"] else 1


if __name__ == "__main__":
    sys.exit(main())
