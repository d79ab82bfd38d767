"""Benchmark: grasp synthesis, seconds per grasp per hand, this package beside an older revision.

Per hand of ``studies/any_hand.py`` (the same sources, objects, fingers and material), a cold
``synthesize_grasp`` as the study runs it: the hand freshly loaded, so the time includes
building its NLPs. With ``--old REV`` the package at git revision REV (``studies/old_code.py``)
synthesises the same grasp in the same process, the two interleaved hand by hand (the ratio
holds on a shared machine). Figures are CPU seconds of the thread (``time.thread_time``: other
processes' load does not count) and wall seconds, the medians of ``--repeat`` rounds. Before
the rounds each package synthesises one three-finger grasp, so neither pays a first use of
numba (``lines.SMALL_BATCH``) or of CasADi's plugins inside a figure.

Also per hand: the grasp each found (fingers, margin [deg], room kept), and whether the two
agree (the same fingers, room and margin to 0.01°).

Goal (issue 10 §4): synthesis <= 2 s per grasp.

    python studies/bench_synthesis.py [--old REV] [--hands NAME ...] [--repeat N] [--json]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import any_hand  # noqa: E402
import old_code  # noqa: E402

import graspopt as go  # noqa: E402
from graspopt.model.generator import HandParameters  # noqa: E402

#: The rows over 2 s before this benchmark existed (/work/notes/closing_round3.md), and the prototype.
DEFAULT_HANDS = (
    "prototype",
    "allegro-right",
    "allegro-left",
    "allegro-right-cube",
    "generated-3",
    "dexmate-f5d6",
    "trifinger-pro",
    "allegro-four",
)


def _case(package, name: str):  # noqa: ANN001, ANN202
    """(hand source, load keywords, object, fingers) of a study row, in ``package``'s types."""
    source, keywords, obj = any_hand.HANDS[name]
    if isinstance(source, HandParameters):
        source = package.HandParameters(**dataclasses.asdict(source))
    elif isinstance(source, Path):
        source = str(source)
    if isinstance(obj, go.Sphere):
        obj = package.Sphere(diameter=obj.diameter)
    else:
        obj = package.Cube(size=obj.size)
    return source, keywords, obj, any_hand.FINGERS.get(name)


def timed(package, name: str) -> dict:  # noqa: ANN001
    """One cold synthesis of row ``name`` by ``package``: thread CPU and wall seconds, and the grasp."""
    source, keywords, obj, fingers = _case(package, name)
    hand = package.load_hand(source, **keywords)
    w0, c0 = time.perf_counter(), time.thread_time()
    g = package.synthesize_grasp(hand, obj, any_hand.MATERIAL, fingers=fingers)
    cpu, wall = time.thread_time() - c0, time.perf_counter() - w0
    rep = g.synthesis
    return {
        "cpu_s": cpu,
        "wall_s": wall,
        "fingers": list(rep.fingers),
        "margin_deg": math.degrees(rep.margin),
        "room_mm": 1e3 * rep.room,
    }


def _warm(package) -> None:  # noqa: ANN001
    hand = package.load_hand(package.HandParameters(name="warm", n_fingers=3))
    package.synthesize_grasp(hand, package.Sphere(diameter=0.060), any_hand.MATERIAL, fingers=("A", "B", "C"))


def run(names: list[str], old: str | None, repeat: int) -> dict:
    """Per hand the medians of ``repeat`` rounds, new (and old) interleaved."""
    packages = {"new": go}
    if old is not None:
        packages["old"] = old_code.load(old)
    for package in packages.values():
        _warm(package)
    rows = {}
    for name in names:
        runs: dict[str, list[dict]] = {k: [] for k in packages}
        for _ in range(repeat):
            for k, p in packages.items():
                runs[k].append(timed(p, name))
        row = {}
        for k, results in runs.items():
            row[k] = dict(results[-1])
            row[k]["cpu_s"] = statistics.median(r["cpu_s"] for r in results)
            row[k]["wall_s"] = statistics.median(r["wall_s"] for r in results)
        if "old" in row:
            a, b = row["new"], row["old"]
            row["cpu_ratio_new_over_old"] = a["cpu_s"] / b["cpu_s"]
            row["same_grasp"] = (
                a["fingers"] == b["fingers"] and a["room_mm"] == b["room_mm"]
                and abs(a["margin_deg"] - b["margin_deg"]) <= 0.01
            )  # fmt: skip
        rows[name] = row
    return {"material": any_hand.MATERIAL, "old": old, "repeat": repeat, "goal_s": 2.0, "hands": rows}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--old", default=None, help="a git revision to time beside this package")
    parser.add_argument("--hands", nargs="+", default=list(DEFAULT_HANDS), choices=list(any_hand.HANDS))
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    out = run(args.hands, args.old, max(1, args.repeat))
    if args.json:
        print(json.dumps(out))
        return 0
    head = "| hand | new CPU / wall [s] | new grasp |" + (
        " old CPU / wall [s] | old grasp | new / old |" if args.old else ""
    )
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    for name, row in out["hands"].items():
        cells = [name]
        for k in ("new", "old") if args.old else ("new",):
            r = row[k]
            room = f"{r['room_mm']:g} mm room" if r["room_mm"] > 0 else "no room"
            cells += [
                f"{r['cpu_s']:.2f} / {r['wall_s']:.2f}",
                f"{'+'.join(r['fingers'])} {r['margin_deg']:.2f} deg, {room}",
            ]
        if args.old:
            cells.append(f"{row['cpu_ratio_new_over_old']:.2f}{'' if row['same_grasp'] else ' (other grasp)'}")
        print("| " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
