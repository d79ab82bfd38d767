"""The command line under hostile arguments: one error line and status 1, or argparse's 2.

Every case runs ``graspopt`` in-process and asserts the documented outcome: exit status 1 with
exactly one line ``graspopt: error: ...`` naming what was wrong (status 2 and argparse's
usage for what argparse refuses), nothing on stdout, and never a traceback or a hang.
(``--rotate x abc``, ``--rotate y inf``'s numpy warning and ``simulate --object sphere:1e-3``
belong to the CLI's own issue slice.)
"""

from __future__ import annotations

import pytest
from corpus import within

from graspopt.interface.cli import main

LONG = "x" * 5000

#: argv -> (exit status, words the error line must hold). Numbers the user types are checked by
#: the command line in the units typed (interface/options.py), so those errors name the flag.
CASES = {
    ("plan", "--steps", "0"): (1, "steps: expected an integer >= 1"),
    ("plan", "--steps", "-1"): (1, "steps: expected an integer >= 1"),
    ("plan", "--steps", "100001"): (1, "MAX_STEPS"),
    ("plan", "--steps", "1000000000"): (1, "MAX_STEPS"),
    ("plan", "--steps", "100000000000000000000"): (1, "MAX_STEPS"),
    ("plan", "--steps", "2.5"): (2, "invalid int value"),
    ("plan", "--steps", "abc"): (2, "invalid int value"),
    ("plan", "--object", "sphere:70000"): (1, "object: expected a size of at most 1000 mm"),
    ("plan", "--object", "cube:5000"): (1, "size"),
    ("plan", "--object", "sphere:abc"): (1, "object"),
    ("plan", "--object", "sphere:-1"): (1, "object: expected a finite size > 0 mm"),
    ("plan", "--object", "sphere:0"): (1, "object: expected a finite size > 0 mm"),
    ("plan", "--object", "sphere:nan"): (1, "object: expected a finite size > 0 mm"),
    ("plan", "--object", "sphere:inf"): (1, "object: expected a finite size > 0 mm"),
    ("plan", "--object", "cube:1e400"): (1, "size"),
    ("plan", "--object", "ball:70"): (1, "object"),
    ("plan", "--object", ""): (1, "object"),
    ("plan", "--translate", "20000", "0", "0"): (1, "--translate: expected at most 1000 mm"),
    ("plan", "--translate", "0", "0", "-1001"): (1, "--translate: expected at most 1000 mm"),
    ("plan", "--translate", "nan", "0", "0"): (1, "--translate: expected a finite number in mm"),
    ("plan", "--translate", "1e400", "0", "0"): (1, "--translate: expected a finite number in mm"),
    ("plan", "--translate", "inf", "0", "0"): (1, "--translate: expected a finite number in mm"),
    ("plan", "--translate", "1", "2"): (2, "expected 3 arguments"),
    ("plan", "--rotate", "y", "1e20"): (1, "--rotate y: expected at most 3600 deg"),
    ("plan", "--rotate", "z", "1e9"): (1, "--rotate z: expected at most 3600 deg"),
    ("plan", "--rotate", "y", "nan"): (1, "--rotate y: expected a finite number in deg"),
    ("plan", "--rotate", "q", "10"): (1, "--rotate"),
    ("plan", "--rotate", "x", "90"): (1, "line through the contacts"),
    ("plan", "--hand", LONG): (1, "source"),
    ("plan", "--hand", "n" * 300): (1, "no URDF file"),
    ("plan", "--hand", "/proc"): (1, "no URDF file"),
    ("plan", "--hand", ""): (1, "no URDF file"),
    ("plan", "--hand", "\0"): (1, "source"),
    ("plan", "--hand", "<robot"): (1, "not well-formed"),
    ("plan", "--material", ""): (1, "unknown material"),
    ("plan", "--material", "rubber"): (1, "unknown material"),
    ("plan", "--solver", "newton"): (2, "invalid choice"),
    ("plan", "--fingers", "Z"): (1, "finger 'Z' not found"),
    ("plan", "--fingers", "A", "A"): (1, "fingers: expected distinct fingers"),
    ("plan", "--fingers", "A"): (1, "two fingers"),
    ("equilibrium", "--q", "1", "2"): (1, "q: expected shape"),
    ("equilibrium", "--q", "nan", "0", "0", "0", "0", "0", "0", "0"): (1, "--q: expected a finite number in deg"),
    ("equilibrium", "--q", "abc"): (1, "--q: expected a number in deg"),
    ("equilibrium", "--material", "x"): (1, "unknown material"),
    ("domain", "--finger", "Z"): (1, "finger 'Z' not found"),
    ("domain", "--material", "nope"): (1, "unknown material"),
    ("tasks", "--steps", "0"): (1, "steps"),
    ("tasks", "--steps", "1000000000"): (1, "MAX_STEPS"),
    ("tasks", "--material", "nope"): (1, "unknown material"),
    ("hand", "--hand", "nope.urdf"): (1, "no URDF file"),
    ("hand", "--hand", LONG): (1, "source"),
    ("materials", "--bogus"): (2, "unrecognized arguments"),
    (): (2, "required"),
    ("nope",): (2, "invalid choice"),
}


@pytest.mark.parametrize("argv", list(CASES), ids=lambda a: " ".join(a)[:60] or "<none>")
def test_a_hostile_command_line_gets_its_documented_error(capsys, argv: tuple[str, ...]) -> None:
    status, words = CASES[argv]

    def run() -> object:
        try:
            return main(list(argv))
        except SystemExit as exc:  # argparse's usage errors
            return exc.code

    code = within(20.0, run)
    out, err = capsys.readouterr()
    assert code == status, err
    assert "Traceback" not in err and out == ""
    lines = err.strip().splitlines()
    if status == 1:
        assert len(lines) == 1 and lines[0].startswith("graspopt: error: "), err
    assert words in lines[-1], err


@pytest.mark.parametrize(
    "args",
    [("hand", "--generate", "{tmp}/h.urdf", "--n-fingers", "1"), ("hand", "--generate", "{tmp}/h.urdf", "--l2", "nan")],
)
def test_bad_generator_parameters_exit_1(capsys, tmp_path, args: tuple[str, ...]) -> None:
    code = main([a.format(tmp=tmp_path) for a in args])
    _, err = capsys.readouterr()
    assert code == 1 and err.count("\n") == 1 and err.startswith("graspopt: error: ")
    assert not (tmp_path / "h.urdf").exists()  # refused before anything was written
