"""The n >= 3 equilibrium's two LP engines on seeded grasps: verdicts and margins compared.

The default engine (``backend="auto"``: the search compiled by numba, each LP on the simplex of
:mod:`graspopt.contact.wrench_lp`) against the reference engine (``backend="highs"``: the same
search in CPython, each LP on HiGHS through CasADi), on seeded grasps of

- the Allegro (index, middle, thumb; and with the ring finger), uniform in its joint limits;
- the generated three-finger hand, within ±``--spread`` rad of its ring start;

each without a load and with the 70 mm PLA sphere's weight (at the world origin for the
Allegro, at the ring grasp's centre for the generated hand), dragon-skin-30. Printed per case:
grasps, holding fraction, verdicts that differ, the largest margin difference [rad], and the
time per grasp of each engine.

    python studies/wrench_engines.py [--n 2000] [--n-reference 2000] [--json]
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

import graspopt
from graspopt.contact.fingertips import contact_frames
from graspopt.contact.wrench import gravity_wrench, object_mass, wrench_equilibrium
from graspopt.planning.ring import ring_grasp


def cases(n: int, spread: float, seed: int) -> list[tuple[str, list, np.ndarray]]:
    """(name, frames of n grasps, gravity wrench) per hand."""
    rng = np.random.default_rng(seed)
    sphere = graspopt.Sphere()
    mass = object_mass(sphere)
    out = []
    allegro = graspopt.load_hand("allegro-right")
    for fingers in (("index", "middle", "thumb"), ("index", "middle", "ring", "thumb")):
        q = allegro.lower + (allegro.upper - allegro.lower) * rng.random((n, allegro.nq))
        fr = contact_frames(allegro, q, fingers)
        out.append((f"allegro {'+'.join(fingers)}", [fr[f] for f in fingers], gravity_wrench(mass, np.zeros(3))))
    hand = graspopt.load_hand(graspopt.HandParameters(name="ring3", n_fingers=3))
    g = ring_grasp(hand, sphere)
    q = np.clip(g.q + rng.uniform(-spread, spread, (n, hand.nq)), hand.lower, hand.upper)
    fr = contact_frames(hand, q, g.fingers)
    out.append(("generated 3-finger", [fr[f] for f in g.fingers], gravity_wrench(mass, g.obj.com)))
    return out


def run(n: int, n_ref: int, spread: float, seed: int, material: str) -> list[dict]:
    contact = graspopt.resolve_contact(material)
    mu, r = contact.friction_coefficient, contact.clearance_radius
    rows = []
    for name, frames, w in cases(n, spread, seed):
        for load in (None, w):
            t0 = time.perf_counter()
            fast = wrench_equilibrium(frames, mu, r, load)
            t_fast = (time.perf_counter() - t0) / n
            few = [
                graspopt.contact.frames.ContactFrame(f.point[:n_ref], f.normal[:n_ref], f.tangent1[:n_ref])
                for f in frames
            ]
            t0 = time.perf_counter()
            ref = wrench_equilibrium(few, mu, r, load, backend="highs")
            t_ref = (time.perf_counter() - t0) / n_ref
            d = np.abs(fast.margin[:n_ref] - ref.margin)
            rows.append(
                {
                    "case": name,
                    "load": "gravity" if load is not None else "none",
                    "grasps": n_ref,
                    "holds_fraction": float(np.mean(ref.holds)),
                    "verdicts_differ": int(np.sum(fast.holds[:n_ref] != ref.holds)),
                    "max_margin_difference_rad": float(d.max()),
                    "us_per_grasp_default": t_fast * 1e6,
                    "us_per_grasp_highs": t_ref * 1e6,
                }
            )
            print(
                f"{name:34s} {rows[-1]['load']:8s} {n_ref:6d} grasps  {rows[-1]['holds_fraction']:6.1%} hold  "
                f"{rows[-1]['verdicts_differ']:3d} verdicts differ  max |Δmargin| {d.max():.1e} rad  "
                f"default {t_fast * 1e3:8.2f} ms/grasp (batch {n})  HiGHS {t_ref * 1e3:8.2f} ms/grasp",
                flush=True,
            )
    return rows


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=2000, help="grasps per case for the default engine")
    p.add_argument("--n-reference", type=int, default=2000, help="of them, with HiGHS too (compared)")
    p.add_argument("--spread", type=float, default=0.15, help="generated hand: ± rad about the ring start")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--material", default="dragon-skin-30")
    p.add_argument("--json", action="store_true", help="print a JSON list on the last line")
    args = p.parse_args(argv)
    if args.n < 1 or not 1 <= args.n_reference <= args.n:
        p.error("expected --n >= 1 and 1 <= --n-reference <= --n")
    rows = run(args.n, args.n_reference, args.spread, args.seed, args.material)
    total = sum(r["grasps"] for r in rows)
    print(f"total {total} grasps compared, {sum(r['verdicts_differ'] for r in rows)} verdicts differ")
    if args.json:
        print(json.dumps(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
