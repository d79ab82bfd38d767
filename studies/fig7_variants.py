"""Figure 7 three ways: the paper's symmetric bend, an asymmetric one, a physically consistent one.

The 16-line test (graspopt.contact.cones.pair_equilibrium) against the intersection angle φ of
the distal phalanges, on the prototype at the paper's start (70 mm sphere), per material:

- **paper** (Fig. 7, as studies/fig7_equilibrium_vs_phi.py): both θ3 += φ/2, the contacts where
  the fingertips' contact frames go (FK). Lost at φ = 2λ whatever r (model.md), but there the
  pads cut into the sphere (``penetration``: R − |c − centre|; ``plane_overlap``: R − the
  centre's distance from the pad plane, at the loss).
- **asymmetric**: finger A's θ3 += φ alone, B holds; contacts by FK. The line between the
  contacts is no longer symmetric about the normals, so the clearance r matters: printed
  with the material's r and with r = 0.
- **consistent**: the pads stay tangent to the sphere (its centre fixed, both pads tilted by
  φ/2, each touching at the foot of the perpendicular from the centre: the rolled contact of
  graspopt.sim.experiments.phi_drop); and **consistent-asymmetric**: pad A alone tilted by φ,
  tangent. No pad enters the sphere.

MuJoCo beside them (graspopt.sim.experiments.phi_drop without gravity: the sphere escapes 1 mm
from its place): the symmetric rolled bend (split ½, ½) and the asymmetric one (1, 0) — the
physical counterparts of the two consistent sweeps. ``--no-mujoco`` skips them.

    python studies/fig7_variants.py --out out/fig7 [--step 0.5] [--no-mujoco] [--json]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from graspopt.contact.cones import pair_equilibrium
from graspopt.contact.fingertips import contact_frames
from graspopt.contact.frames import ContactFrame
from graspopt.contact.materials import resolve_contact
from graspopt.model.hand import load_hand
from graspopt.model.objects import Sphere
from graspopt.planning.start import initial_grasp
from graspopt.units import table

MATERIALS = ("dragon-skin-30", "ecoflex-00-50", "ecoflex-00-30")
PHI_MAX = math.radians(140.0)
SWEEPS = ("paper", "asymmetric", "consistent", "consistent-asymmetric")


def frames(kind: str, phi: np.ndarray, hand, grasp) -> tuple[ContactFrame, ContactFrame, np.ndarray]:  # noqa: ANN001
    """Both contact frames along a sweep ``(N,)`` [rad], and the pads' penetration into the sphere [m]."""
    fa, fb = grasp.fingers
    centre, radius = grasp.obj.com, grasp.obj.half_width
    if kind in ("paper", "asymmetric"):
        share = (0.5, 0.5) if kind == "paper" else (1.0, 0.0)
        q = np.tile(grasp.q, (phi.shape[0], 1))
        for f, s in zip((fa, fb), share, strict=True):
            q[:, hand.finger(f).q_indices[2]] += s * phi
        fr = contact_frames(hand, q)
        # Depth of the contact point inside the sphere: R − its distance from the centre.
        pen = np.max([radius - np.linalg.norm(fr[f].point - centre, axis=1) for f in (fa, fb)], axis=0)
        return fr[fa], fr[fb], pen
    share = (0.5, 0.5) if kind == "consistent" else (1.0, 0.0)
    out = []
    for f, s in zip((fa, fb), share, strict=True):
        e_x, _, e_z = hand.finger_axes(f, grasp.q)
        omega = math.pi / 2 - s * phi
        n = np.sin(omega)[:, None] * e_x - np.cos(omega)[:, None] * e_z  # pad normal, tilted down by ψ
        d = np.cos(omega)[:, None] * e_x + np.sin(omega)[:, None] * e_z  # along the distal link
        out.append(ContactFrame(centre - radius * n, n, d))
    return out[0], out[1], np.zeros(phi.shape[0])


def loss(kind: str, material: str, hand, grasp, r_scale: float = 1.0, tol: float = math.radians(0.01)) -> float | None:  # noqa: ANN001
    """φ where the grasp stops holding [rad] (first failure on a 0.5° grid, then bisection), None if never."""
    c = resolve_contact(material)
    mu, r = c.friction_coefficient, r_scale * c.clearance_radius

    def holds(phi: np.ndarray) -> np.ndarray:
        a, b, _ = frames(kind, phi, hand, grasp)
        return np.asarray(pair_equilibrium(a, b, mu, r).holds)

    grid = np.arange(0.0, PHI_MAX + 1e-9, math.radians(0.5))
    h = holds(grid)
    fails = np.flatnonzero(~h)
    if not h[0] or fails.size == 0:
        return None
    lo, hi = grid[fails[0] - 1], grid[fails[0]]
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if holds(np.array([mid]))[0] else (lo, mid)
    return 0.5 * (lo + hi)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/fig7"))
    parser.add_argument("--material", nargs="+", default=list(MATERIALS))
    parser.add_argument("--no-mujoco", action="store_true", help="skip the MuJoCo sweeps")
    parser.add_argument("--json", action="store_true", help="print the results as JSON on the last line")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    hand = load_hand()
    grasp = initial_grasp(hand, Sphere())
    deg = lambda v: None if v is None else math.degrees(v)  # noqa: E731
    rows = []
    for m in args.material:
        lam = resolve_contact(m).friction_angle
        row = {"material": m, "two_lambda_deg": math.degrees(2 * lam)}
        for kind in SWEEPS:
            phi = loss(kind, m, hand, grasp)
            row[f"{kind}_deg"] = deg(phi)
            if phi is not None:
                a, b, pen = frames(kind, np.array([phi]), hand, grasp)
                row[f"{kind}_penetration_mm"] = 1e3 * float(pen[0])
                row[f"{kind}_plane_overlap_mm"] = 1e3 * max(
                    grasp.obj.half_width - float((grasp.obj.com - fr.point[0]) @ fr.normal[0]) for fr in (a, b)
                )
        row["asymmetric_r0_deg"] = deg(loss("asymmetric", m, hand, grasp, r_scale=0.0))
        if not args.no_mujoco:
            from graspopt.sim.experiments import phi_drop

            # Escape: 1 mm from its place (symmetric: nothing moves the sphere while the grip
            # holds); 10 mm asymmetric, where pad A rolls round the sphere against B's grip and
            # carries it along by millimetres while still holding it.
            for label, split, gone in (("mujoco_symmetric", (0.5, 0.5), None), ("mujoco_asymmetric", (1.0, 0.0), 0.01)):
                t = phi_drop(m, gravity=False, hand=hand, split=split, drop_distance=gone)
                row[f"{label}_deg"] = math.degrees(t.phi_measured) if t.dropped else None
                row[f"{label}_reached_deg"] = math.degrees(t.phi_measured)
                row[f"{label}_note"] = t.reason
        rows.append(row)
    f = lambda v: "-" if v is None else f"{v:.1f}"  # noqa: E731
    headers = ["material", "2λ", "paper", "depth / overlap [mm]", "asym.", "asym. r=0", "consistent", "consist.-asym."]
    if not args.no_mujoco:
        headers += ["MuJoCo sym.", "MuJoCo asym."]
    body = []
    for r in rows:
        line = [r["material"], f(r["two_lambda_deg"]), f(r["paper_deg"])]
        line += [f"{f(r.get('paper_penetration_mm'))} / {f(r.get('paper_plane_overlap_mm'))}"]
        line += [f(r["asymmetric_deg"]), f(r["asymmetric_r0_deg"]), f(r["consistent_deg"])]
        line += [f(r["consistent-asymmetric_deg"])]
        if not args.no_mujoco:
            for label in ("mujoco_symmetric", "mujoco_asymmetric"):
                why = "joint limit" if "limits" in r[label + "_note"] else "end"
                held = f"held to {r[label + '_reached_deg']:.1f} ({why})"
                line.append(f(r[label + "_deg"]) if r[label + "_deg"] is not None else held)
        body.append(line)
    print(
        "φ at the loss of equilibrium [deg]; paper sweep at its loss: depth of a contact point inside the sphere "
        "(R − |c − centre|) / how far the sphere overlaps a pad's plane (R − distance of the centre from it)"
    )
    print(table(headers, body))
    _figure(args.out / "fig7_variants.png", rows, hand, grasp)
    print(f"figure: {args.out / 'fig7_variants.png'}")
    if args.json:
        print(json.dumps({"rows": rows}))
    return 0


def _figure(path: Path, rows: list[dict], hand, grasp) -> None:  # noqa: ANN001
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(SWEEPS), figsize=(4 * len(SWEEPS), 3.4), sharey=True)
    phi = np.linspace(0.0, PHI_MAX, 281)
    colours = ("tab:red", "tab:purple", "tab:green")
    for ax, kind in zip(axes, SWEEPS, strict=True):
        for r, col in zip(rows, colours, strict=False):
            c = resolve_contact(r["material"])
            a, b, _ = frames(kind, phi, hand, grasp)
            margin = np.asarray(pair_equilibrium(a, b, c.friction_coefficient, c.clearance_radius).margin)
            ax.plot(np.degrees(phi), np.degrees(margin), color=col, label=r["material"])
            label = "mujoco_symmetric" if kind == "consistent" else "mujoco_asymmetric"
            if kind.startswith("consistent") and r.get(label + "_deg") is not None:
                ax.axvline(r[label + "_deg"], color=col, ls=":", lw=1.2)  # escaped there
            elif kind.startswith("consistent") and r.get(label + "_reached_deg") is not None:
                ax.axvline(r[label + "_reached_deg"], color=col, ls="-.", lw=0.8)  # still held there
        ax.axhline(0.0, color="k", lw=0.6)
        note = " (MuJoCo: dotted escaped, dash-dot held)" if kind.startswith("consistent") else ""
        ax.set_title(kind + note, fontsize=8)
        ax.set_xlabel("φ [deg]")
    axes[0].set_ylabel("best line's margin [deg]")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
