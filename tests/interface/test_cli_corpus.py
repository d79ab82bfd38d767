"""A seeded corpus of hostile command lines: never a raw crash, a warning or a stray stderr line.

Numbers, output paths, custom materials, --q/--com, fingers, --lock and --tip.

Every case must end in one of the documented outcomes: exit 0 with an empty stderr, or exit 1
(2 for usage errors) with stderr lines that all read ``graspopt: error: ...``. pytest's
``filterwarnings = error`` turns any numpy RuntimeWarning into a failure of its case.
"""

from __future__ import annotations

import random

import pytest

from graspopt.interface.cli import main

NUMBERS = ["0", "1", "-1", "5", "1e308", "-1e308", "nan", "inf", "-inf", "abc", "1e-320", "", "0x10", "1,5"]
NUMBERS += ["3600", "3601", "10000", "10001", "-0"]


def corpus(seed: int, n: int, tmp: str) -> list[list[str]]:
    rng = random.Random(seed)

    def num() -> str:
        return rng.choice(NUMBERS)

    cases = []
    for _ in range(n):
        cmd = rng.choice(["plan", "equilibrium", "domain", "tasks", "hand", "materials"])
        a = [cmd]
        if cmd in ("plan", "domain", "equilibrium"):
            if rng.random() < 0.3:
                a += ["--object", rng.choice(["sphere", "cube", "ball"]) + ":" + num()]
            if rng.random() < 0.3:
                a += ["--material", rng.choice([f"E={num()},mu={num()}", f"r={num()},mu={num()}", f"mu={num()}"])]
        if cmd == "plan":
            if rng.random() < 0.5:
                a += ["--translate", num(), num(), num()]
            if rng.random() < 0.4:
                a += ["--rotate", rng.choice("xyzw"), num()]
            if rng.random() < 0.3:
                a += ["--steps", rng.choice(["1", "2", "abc", "0", "-1"])]
            if rng.random() < 0.2:
                a += ["--plot", rng.choice(["/proc/x.png", f"{tmp}/a/p.png", tmp, f"{tmp}/noext", "/dev/null"])]
            if rng.random() < 0.2:
                a += ["--fingers", *rng.choice([["A"], ["A", "B"], ["B", "A"], ["A", "A"], ["Z"]])]
        if cmd in ("plan", "domain", "tasks", "equilibrium") and rng.random() < 0.3:
            a += ["--q"] + [rng.choice(["0", "10", "40", "-50", num()]) for _ in range(rng.choice([3, 8, 8, 9]))]
        if cmd in ("plan", "domain", "tasks") and rng.random() < 0.3:
            a += ["--com", num(), num(), num()]
        if cmd == "tasks":
            a += ["--task", rng.choice("abcd"), "--object", rng.choice(["sphere", "cube"]), "--steps", "1"]
            a += ["--material", rng.choice(["ecoflex-00-30", "E=1,mu=1", "r=0,mu=0.5"])]
            if rng.random() < 0.2:
                a += ["--plot-dir", rng.choice(["/proc/x", f"{tmp}/d", "/etc/hostname/sub", f"{tmp}/file/sub"])]
        if cmd == "domain":
            a += ["--method", "analytic"]
            if rng.random() < 0.3:
                a += ["--finger", rng.choice(["A", "B", "Z"])]
        if cmd == "hand":
            if rng.random() < 0.6:
                a += ["--generate", rng.choice([f"{tmp}/h.urdf", "/proc/h.urdf", tmp, "h", f"{tmp}/file/h.urdf"])]
            for key in ("--l2", "--l3", "--base-radius", "--fingertip-radius"):
                if rng.random() < 0.2:
                    a += [key, num()]
            if rng.random() < 0.2:
                a += ["--n-fingers", rng.choice(["1", "2", "3", "abc"])]
        if cmd != "materials" and "--generate" not in a and rng.random() < 0.15:
            a += rng.choice([["--lock", f"A_joint1={num()}"], ["--tip", f"A=A_link4@{num()},0,30"], ["--lock", num()]])
        if cmd == "hand" and "--generate" not in a and rng.random() < 0.3:
            a += ["--q"] + [rng.choice(["0", "10", num()]) for _ in range(rng.choice([3, 8, 8]))]
        if rng.random() < 0.3:
            a.append("--json")
        cases.append(a)
    return cases


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_hostile_command_lines_end_in_a_documented_outcome(seed, tmp_path, capsys, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "file").write_text("")
    outcomes = []
    for argv in corpus(seed, 30, str(tmp_path)):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse: usage errors and --help
            code = exc.code
        out, err = capsys.readouterr()
        lines = err.splitlines()
        if code == 0:
            assert lines == [], argv
        else:
            assert code in (1, 2), argv
            assert lines and all(line.startswith("graspopt: error: ") for line in lines), (argv, err)
            if code == 2:
                assert len(lines) == 1 and out == "", argv
        outcomes.append(code)
    assert 0 in outcomes and 1 in outcomes  # the corpus reaches both the work and the errors
    assert (tmp_path / "file").read_text() == ""
