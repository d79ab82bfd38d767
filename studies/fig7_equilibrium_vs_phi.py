"""Figure 7: grasp equilibrium against the intersection angle φ of the distal phalanges.

Set-up (paper sec. IV-A, model.md "Figure 7"): the prototype hand at the paper's start
(:func:`graspopt.initial_grasp` with the 70 mm sphere: distal phalanges parallel, the centre
of mass midway between the fingertips). Then both fingers "bend the middle phalanx inwards":

- the motion, precisely: θ3 (the joint between L2 and the middle phalanx L3) of both fingers
  is increased by φ/2 each, θ1, θ2 and θ4 stay at the start's values. L3 and L4 turn rigidly
  about joint 3, so each distal phalanx L4 tilts by φ/2 towards the palm centre and the two
  distal phalanges (parallel at the start) meet at the angle φ;
- the contact points move with the fingertips: the object is assumed to stay where the
  fingertips put it, i.e. the study evaluates the equilibrium of each configuration (the
  16-line test of section II, :func:`graspopt.equilibrium`), as the paper's Fig. 7 does —
  not an object that follows or slips;
- φ runs from 0° to 140° (the paper's range). The test does not look at joint limits: on the
  prototype θ3 leaves its upper limit (120°) beyond φ ≈ 76.5°; those configurations are still
  evaluated and marked ``within_joint_limits = False`` in the CSV (grey in the figure).

Expectation (model.md): in this symmetric bend each pad normal tilts by φ/2 from the line
between the contacts, and any corner-to-corner line that tilts towards one normal tilts away
from the other; so the best line's margin is λ − φ/2 and the grasp is lost at φ = 2λ,
whatever the clearance radius r. The softness shows here through μ (λ = atan μ); r only in
asymmetric configurations (the θ1 domain). ``tests/test_fig7.py`` holds the sweep to this.

Output, in the folder given by ``--out``: one CSV per material, ``fig7_<material>.csv``
(columns ``material, phi_deg, holds, margin_rad, margin_deg, within_joint_limits,
contact_distance_m``), and the figure ``fig7_equilibrium_vs_phi.png`` (holds / fails against
φ per material, and the margin). Printed: per material the angle where the equilibrium is
lost, by bisection to ``--tolerance`` (0.01°), the last line a JSON object with ``--json``.

    python studies/fig7_equilibrium_vs_phi.py --out out/fig7 [--step 1] [--json]
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspopt.contact.equilibrium import equilibrium
from graspopt.contact.fingertips import contact_frames
from graspopt.contact.materials import Material, get_material, resolve_contact
from graspopt.errors import InvalidInput
from graspopt.model.hand import Hand, load_hand
from graspopt.model.objects import Sphere
from graspopt.planning.start import initial_grasp

#: The paper's φ range [deg] (Fig. 7: "range from 0 to 140").
PHI_MAX_DEG = 140.0
#: The paper's fingertips, from the hardest to the softest (Shore 30A > 00-50 > 00-30).
PAPER_MATERIALS = ("dragon-skin-30", "ecoflex-00-50", "ecoflex-00-30")
MIDDLE_JOINT = 2  # θ3 is the third joint of each finger (index into finger.q_indices)


@dataclass(frozen=True)
class Setup:
    """The study's hand and start.

    Attributes:
        hand: The prototype hand.
        start: The paper's start configuration [rad].
        middle: Indices into q of the two fingers' θ3.
    """

    hand: Hand
    start: np.ndarray
    middle: tuple[int, int]


@dataclass(frozen=True)
class Sweep:
    """One material's sweep over φ.

    Attributes:
        material: Registry name of the material.
        friction_angle: λ = atan μ [rad].
        clearance_radius: r [m].
        phi: The intersection angles [rad].
        holds: Whether the grasp holds at each φ.
        margin: The best line's signed margin at each φ [rad].
        within_limits: Whether every joint is within its limits at each φ.
        contact_distance: |c_B − c_A| at each φ [m].
    """

    material: str
    friction_angle: float
    clearance_radius: float
    phi: np.ndarray
    holds: np.ndarray
    margin: np.ndarray
    within_limits: np.ndarray
    contact_distance: np.ndarray


@dataclass(frozen=True)
class Loss:
    """Where a material loses equilibrium along the bend.

    Attributes:
        material: Registry name.
        phi: The loss angle, midpoint of the final bracket [rad].
        bracket: (last φ that holds, first φ that fails) [rad], narrower than the tolerance.
    """

    material: str
    phi: float
    bracket: tuple[float, float]


def setup() -> Setup:
    """The prototype at the paper's start (70 mm sphere)."""
    hand = load_hand("prototype")
    start = initial_grasp(hand, Sphere()).q
    a, b = (f.q_indices[MIDDLE_JOINT] for f in hand.fingers)
    return Setup(hand, start, (a, b))


def bent(s: Setup, phi: object) -> np.ndarray:
    """Configurations with both θ3 increased by φ/2: ``(N, nq)`` for φ of shape ``(N,)`` [rad]."""
    phi = np.atleast_1d(np.asarray(phi, dtype=float))
    q = np.tile(s.start, (phi.shape[0], 1))
    for i in s.middle:
        q[:, i] += 0.5 * phi
    return q


def sweep(s: Setup, material: str | Material, phi: object) -> Sweep:
    """The equilibrium along the bend, at the angles ``phi`` [rad] (one batched call)."""
    contact = resolve_contact(material)
    q = bent(s, phi)
    res = equilibrium(s.hand, q, contact)
    frames = contact_frames(s.hand, q)
    ca, cb = (frames[f.name].point for f in s.hand.fingers)
    return Sweep(
        material=contact.material.name,
        friction_angle=contact.friction_angle,
        clearance_radius=contact.clearance_radius,
        phi=np.atleast_1d(np.asarray(phi, dtype=float)),
        holds=np.asarray(res.holds),
        margin=np.asarray(res.margin),
        within_limits=s.hand.within_limits(q).all(axis=1),
        contact_distance=np.linalg.norm(cb - ca, axis=1),
    )


def loss_angle(s: Setup, material: str | Material, tolerance: float, hi: float | None = None) -> Loss:
    """The φ where the grasp stops holding, by bisection to ``tolerance`` [rad].

    Starts from [0, ``hi``] (default 140°): the grasp must hold at 0 and fail at ``hi``.

    Raises:
        InvalidInput: The grasp fails at φ = 0 or still holds at ``hi`` (no loss to find).
    """
    lo, hi = 0.0, math.radians(PHI_MAX_DEG) if hi is None else hi
    ends = sweep(s, material, [lo, hi]).holds
    if not ends[0] or ends[1]:
        raise InvalidInput(
            f"{get_material(material).name}: expected the grasp to hold at φ = 0 and fail at "
            f"φ = {math.degrees(hi):g}°, got holds = {bool(ends[0])} and {bool(ends[1])}"
        )
    while hi - lo > tolerance:
        mid = 0.5 * (lo + hi)
        if sweep(s, material, [mid]).holds[0]:
            lo = mid
        else:
            hi = mid
    return Loss(get_material(material).name, 0.5 * (lo + hi), (lo, hi))


def theta3_limit_phi(s: Setup) -> float:
    """The φ beyond which some θ3 leaves its upper limit [rad]."""
    return min(2.0 * (float(s.hand.upper[i]) - float(s.start[i])) for i in s.middle)


def write_csv(path: Path, sw: Sweep) -> None:
    """One material's sweep as CSV (degrees in ``phi_deg`` and ``margin_deg``, SI otherwise)."""
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            ["material", "phi_deg", "holds", "margin_rad", "margin_deg", "within_joint_limits", "contact_distance_m"]
        )
        for k in range(sw.phi.shape[0]):
            w.writerow(
                [
                    sw.material,
                    f"{math.degrees(sw.phi[k]):.6f}",
                    int(sw.holds[k]),
                    repr(float(sw.margin[k])),
                    f"{math.degrees(sw.margin[k]):.6f}",
                    int(sw.within_limits[k]),
                    repr(float(sw.contact_distance[k])),
                ]
            )


def plot(path: Path, sweeps: Sequence[Sweep], losses: Sequence[Loss], limit_phi: float) -> None:
    """The figure: holds / fails against φ per material (top), the margin (bottom)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7.0, 6.0), sharex=True, gridspec_kw={"height_ratios": [1, 2]})
    colors = ("tab:red", "tab:orange", "tab:blue")
    for k, (sw, loss) in enumerate(zip(sweeps, losses, strict=True)):
        deg = np.degrees(sw.phi)
        color = colors[k % len(colors)]
        label = get_material(sw.material).display_name
        top.scatter(deg[sw.holds], np.full(int(sw.holds.sum()), k), marker="o", s=14, color=color)
        top.scatter(deg[~sw.holds], np.full(int((~sw.holds).sum()), k), marker="x", s=14, color="0.5")
        top.axvline(math.degrees(loss.phi), ymin=(k + 0.1) / len(sweeps), ymax=(k + 0.9) / len(sweeps), color=color)
        bottom.plot(
            deg, np.degrees(sw.margin), color=color, label=f"{label}: lost at φ = {math.degrees(loss.phi):.2f}°"
        )
        bottom.axvline(math.degrees(loss.phi), color=color, linestyle=":", linewidth=1)
    top.set_yticks(range(len(sweeps)), [get_material(sw.material).display_name for sw in sweeps])
    top.set_ylim(-0.5, len(sweeps) - 0.5)
    top.set_title("Grasp equilibrium against the intersection angle φ (o holds, x fails)")
    for ax in (top, bottom):
        ax.axvspan(math.degrees(limit_phi), PHI_MAX_DEG, color="0.9", zorder=0)
    bottom.axhline(0.0, color="k", linewidth=0.8)
    bottom.set_xlabel("intersection angle φ of the distal phalanges [deg]")
    bottom.set_ylabel("margin of the best line [deg]")
    bottom.set_xlim(0.0, PHI_MAX_DEG)
    bottom.legend(
        loc="upper right",
        fontsize=8,
        title=f"grey: θ3 beyond its limit (φ > {math.degrees(limit_phi):.1f}°)",
        title_fontsize=8,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def run(out: Path, step_deg: float, tolerance_deg: float, names: Sequence[str] = PAPER_MATERIALS) -> dict:
    """Sweep, bisect, write the CSVs and the figure; return the summary."""
    out.mkdir(parents=True, exist_ok=True)
    s = setup()
    n = int(round(PHI_MAX_DEG / step_deg)) + 1
    phi = np.radians(np.linspace(0.0, PHI_MAX_DEG, n))
    sweeps = [sweep(s, name, phi) for name in names]
    losses = [loss_angle(s, name, math.radians(tolerance_deg)) for name in names]
    files = []
    for sw in sweeps:
        path = out / f"fig7_{sw.material}.csv"
        write_csv(path, sw)
        files.append(str(path))
    limit = theta3_limit_phi(s)
    figure = out / "fig7_equilibrium_vs_phi.png"
    plot(figure, sweeps, losses, limit)
    files.append(str(figure))
    by_softness = sorted(names, key=lambda m: -(get_material(m).youngs_modulus or math.inf))
    angle = {loss.material: loss.phi for loss in losses}
    ordered = all(angle[a] < angle[b] for a, b in zip(by_softness, by_softness[1:], strict=False))
    return {
        "materials": {
            sw.material: {
                "loss_angle_deg": math.degrees(loss.phi),
                "bracket_deg": [math.degrees(x) for x in loss.bracket],
                "expected_two_lambda_deg": math.degrees(2.0 * sw.friction_angle),
                "friction_angle_deg": math.degrees(sw.friction_angle),
                "clearance_radius_m": sw.clearance_radius,
                "within_joint_limits_at_loss": bool(loss.phi <= limit),
            }
            for sw, loss in zip(sweeps, losses, strict=True)
        },
        "hardest_to_softest": list(by_softness),
        "softer_loses_later": ordered,
        "theta3_limit_phi_deg": math.degrees(limit),
        "step_deg": step_deg,
        "tolerance_deg": tolerance_deg,
        "files": files,
    }


def main(argv: list[str] | None = None) -> int:
    """Command line; prints the loss angles, ``--json`` a JSON object on the last line."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, required=True, help="folder for the CSVs and the figure")
    p.add_argument("--step", type=float, default=0.5, help="φ grid step of the sweep [deg] (default 0.5)")
    p.add_argument("--tolerance", type=float, default=0.01, help="bisection tolerance [deg] (default 0.01)")
    p.add_argument("--json", action="store_true", help="print a JSON object on the last line")
    args = p.parse_args(argv)
    if not (0.0 < args.step <= PHI_MAX_DEG and args.tolerance > 0.0):
        p.error(f"expected 0 < --step <= {PHI_MAX_DEG:g} and --tolerance > 0 [deg]")
    res = run(args.out, args.step, args.tolerance)
    print(
        f"Fig. 7 on the prototype: both θ3 += φ/2 from the paper's start; loss angle by bisection to "
        f"{args.tolerance:g}°"
    )
    for name, m in res["materials"].items():
        mat = get_material(name)
        print(
            f"  {mat.display_name:<15} ({mat.hardness}, λ = {m['friction_angle_deg']:.2f}°, "
            f"r = {1e3 * m['clearance_radius_m']:.2f} mm): equilibrium lost at φ = {m['loss_angle_deg']:.2f}° "
            f"(holds at {m['bracket_deg'][0]:.3f}°, fails at {m['bracket_deg'][1]:.3f}°; "
            f"2λ = {m['expected_two_lambda_deg']:.3f}°)"
        )
    print(
        f"  softer fingertip -> larger loss angle: {res['softer_loses_later']}; "
        f"θ3 leaves its limit beyond φ = {res['theta3_limit_phi_deg']:.2f}°"
    )
    print(f"  wrote {', '.join(res['files'])}")
    if args.json:
        print(json.dumps(res))
    return 0


if __name__ == "__main__":
    sys.exit(main())
