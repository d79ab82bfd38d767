"""Two fingers' ``equilibrium()`` of this package against the package at a git revision, bit for bit.

For issue 12's batch and single-call speed work: every answer must stay what it was. On seeded
random configurations of several hands (uniform within the joint limits, plus rows with every
joint at its lower or upper limit, straight fingers where 0 is inside the limits, and rows
near the lower limit), both packages (``studies/old_code.py`` loads the old one beside this one)
compute ``equilibrium(hand, Q, material, fingers=pair)`` for the batch and for single rows;
compared are

- verdicts (``holds``), best lines and margins, as bits (``float64`` viewed as ``int64``);
- the per-grasp fields read after the call (points, normals, per-line flags, friction angle):
  equal (``np.array_equal``) and, where not bit-identical, how many entries differ in bits;
- the batch's contact frames (``contact_frames(hand, Q, pair)``), as bits;
- a batch with a NaN row and a configuration with a NaN: the error's type and message.

Prints one line per hand and the totals; ``--json`` adds a JSON object on the last line.
Exit status 1 if any verdict, best line or margin bit differs, or an error differs.

Usage::

    python studies/cmp_equilibrium_old.py --old 0dce21d
    python studies/cmp_equilibrium_old.py --old HEAD --n 200 --single 20   # smoke
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from importlib import import_module
from pathlib import Path

import numpy as np

import graspopt
from graspopt.contact.fingertips import contact_frames

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import old_code  # noqa: E402

DATA = Path(__file__).resolve().parents[1] / "tests" / "data"
TRIFINGER = DATA / "trifinger_pro" / "trifingerpro.urdf"
FIELDS = ("points_a", "points_b", "normal_a", "normal_b", "in_cone_a", "in_cone_b", "holding", "friction_angle")
MATERIALS = ("dragon-skin-30", "ecoflex-00-30")


def hands(go) -> dict:  # noqa: ANN001 - graspopt or graspopt_old
    """Name -> (hand, finger pair) in package ``go``."""
    allegro = go.load_hand("allegro-right")
    tri = go.load_hand(TRIFINGER, tips={f"f{k}": f"finger_tip_link_{k}" for k in (0, 120, 240)})
    gen = go.load_hand(go.HandParameters(n_fingers=3, mimic_distal=-0.8))
    return {
        "prototype": (go.load_hand("prototype"), ("A", "B")),
        "allegro-right thumb-index": (allegro, (allegro.fingers[-1].name, allegro.fingers[0].name)),
        "generated 3 fingers (mimic) A-C": (gen, ("A", "C")),
        "trifinger-pro f0-f120": (tri, ("f0", "f120")),
    }


def configurations(hand, n: int, seed: int) -> np.ndarray:  # noqa: ANN001
    """``n`` seeded rows within the limits, the first ones at the limits and straight."""
    rng = np.random.default_rng(seed)
    lo, hi = np.asarray(hand.lower), np.asarray(hand.upper)
    q = rng.uniform(lo, hi, (n, hand.nq))
    q[0], q[1] = lo, hi
    q[2] = np.clip(0.0, lo, hi)
    q[3] = lo + 1e-3 * (hi - lo)
    at = rng.random((n // 4, hand.nq)) < 0.5  # a quarter of the rows: random joints at a limit
    q[4 : 4 + n // 4] = np.where(at, np.where(rng.random(at.shape) < 0.5, lo, hi), q[4 : 4 + n // 4])
    return q


def bits(a: np.ndarray) -> np.ndarray:
    """The bits of a float array (int64), or the array itself (bool, int)."""
    a = np.ascontiguousarray(a)
    return a.view(np.int64) if a.dtype == np.float64 else a


def error_of(fn) -> str:  # noqa: ANN001
    """``type: message`` of what ``fn()`` raises, or "no error"."""
    try:
        fn()
    except Exception as e:  # noqa: BLE001 - compared as text
        return f"{type(e).__name__}: {e}"
    return "no error"


def compare_fields(a, b, row: dict) -> None:  # noqa: ANN001 - two PairEquilibrium
    """Count into ``row`` the fields of ``a``, ``b`` that differ, and their entries that differ in bits."""
    for f in FIELDS:
        x, y = getattr(a, f), getattr(b, f)
        row["fields"] += 1
        if x.shape != y.shape or x.dtype != y.dtype or not np.array_equal(x, y):
            row["hard"] += 1
        row["field_bits_differ"] += int(np.count_nonzero(bits(x) != bits(y)))


def compare(old_rev: str, n: int, single: int, seed: int) -> dict:
    """Every hand, both materials: the batch's and ``single`` single calls' answers, old against new."""
    old = import_module(old_code.load(old_rev).__name__)
    rows = []
    for (name, (h_new, pair)), (_, (h_old, _)) in zip(hands(graspopt).items(), hands(old).items(), strict=True):
        Q = configurations(h_new, n, seed)
        row = {"hand": name, "grasps": n, "single": single, "hard": 0, "fields": 0, "field_bits_differ": 0}
        for material in MATERIALS:
            a = graspopt.equilibrium(h_new, Q, material, fingers=pair)
            b = old.equilibrium(h_old, Q, material, fingers=pair)
            for key in ("holds", "margin"):
                row["hard"] += int(np.count_nonzero(bits(getattr(a, key)) != bits(getattr(b, key))))
            row["hard"] += int(np.count_nonzero(a.pair.best_line != b.pair.best_line))
            compare_fields(a.pair, b.pair, row)
            for k in range(single):
                one_a = graspopt.equilibrium(h_new, Q[k], material, fingers=pair)
                one_b = old.equilibrium(h_old, Q[k], material, fingers=pair)
                same = one_a.holds is one_b.holds and bits(np.float64(one_a.margin)) == bits(np.float64(one_b.margin))
                same = same and type(one_a.margin) is type(one_b.margin) and one_a.fingers == one_b.fingers
                row["hard"] += 0 if same else 1
                compare_fields(one_a.pair, one_b.pair, row)
        fa = contact_frames(h_new, Q, pair)  # the batch FK, threaded
        fb = import_module(f"{old.__name__}.contact.fingertips").contact_frames(h_old, Q, pair)
        for f in pair:
            for v in ("point", "normal", "tangent1", "tangent2"):
                x, y = getattr(fa[f], v), getattr(fb[f], v)
                row["fields"] += 1
                row["hard"] += 0 if x.shape == y.shape and np.array_equal(bits(x), bits(y)) else 1
        bad_q = Q[:5].copy()
        bad_q[3, 1] = np.nan
        errors = []
        for args in ((bad_q,), (bad_q[3],)):
            e_new = error_of(lambda a=args, h=h_new, f=pair: graspopt.equilibrium(h, *a, "dragon-skin-30", fingers=f))
            e_old = error_of(lambda a=args, h=h_old, f=pair: old.equilibrium(h, *a, "dragon-skin-30", fingers=f))
            errors.append(e_new)
            row["hard"] += 0 if e_new == e_old and e_new != "no error" else 1
        row["errors"] = errors
        rows.append(row)
    return {"old_rev": old_rev, "seed": seed, "rows": rows, "differ": sum(r["hard"] for r in rows)}


def main(argv: list[str] | None = None) -> int:
    """Command line: one line per hand; ``--json`` adds the JSON object on the last line."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--old", default="0dce21d", help="the git revision to compare with (default 0dce21d)")
    p.add_argument("--n", type=int, default=20_000, help="configurations per hand (batch)")
    p.add_argument("--single", type=int, default=300, help="of them, computed one by one too")
    p.add_argument("--seed", type=int, default=12)
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    res = compare(args.old, max(args.n, 8), min(args.single, args.n), args.seed)
    for r in res["rows"]:
        print(
            f"{r['hand']:34s} {r['grasps']} grasps + {r['single']} single, x{len(MATERIALS)} materials: "
            f"{r['hard']} verdicts/margins/best lines/fields/errors differ; "
            f"{r['field_bits_differ']} field entries differ in bits (of {r['fields']} fields)"
        )
    print(f"against {res['old_rev']}: {res['differ']} differences (margins compared as bits); errors: "
          f"{res['rows'][0]['errors'][0]!r}")  # fmt: skip
    if args.json:
        print(json.dumps(res))
    return 1 if res["differ"] else 0


if __name__ == "__main__":
    sys.exit(main())
