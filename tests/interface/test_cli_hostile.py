"""Hostile command lines: each gets its one documented line ``graspopt: error: ...`` (or works).

In-process through ``main(argv)`` with capsys; a few in a subprocess where what matters is the
process's own stderr (warnings, C++ logs) or its imports.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from graspopt.contact.materials import hertz_contact_radius
from graspopt.interface import cli
from graspopt.interface.cli import build_parser, main
from graspopt.interface.outputs import versions

START_DEG = ["0", "10", "40", "-50", "0", "10", "40", "-50"]


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def one_error(capsys, *argv: str, code: int = 1) -> str:
    """Run, expect exactly one stderr line ``graspopt: error: ...`` and nothing on stdout."""
    try:
        got, out, err = run(capsys, *argv)
    except SystemExit as exc:  # usage errors
        got, (out, err) = exc.code, capsys.readouterr()
    assert got == code, err
    assert out == ""
    assert err.count("\n") == 1 and err.startswith("graspopt: error: "), err
    return err.removeprefix("graspopt: error: ").rstrip("\n")


# ----------------------------------------------------------------------------- --q and --com
def test_com_without_q_is_an_error_not_ignored(capsys) -> None:
    for cmd in ("plan", "domain", "tasks"):
        msg = one_error(capsys, cmd, "--com", "0", "0", "90")
        assert msg.startswith("--com needs --q DEG ..."), (cmd, msg)


def test_q_without_com_is_an_error(capsys) -> None:
    for cmd in ("plan", "domain", "tasks"):
        assert one_error(capsys, cmd, "--q", *START_DEG).startswith("--q needs --com X Y Z [mm]")


def test_q_and_com_mean_the_same_in_plan_domain_and_tasks(capsys, hand, starts) -> None:
    g = starts["sphere"]
    q = [f"{v:.17g}" for v in np.degrees(g.q)]
    com = [f"{v:.17g}" for v in 1e3 * g.com]
    given = ("--q", *q, "--com", *com)
    for cmd, extra in (("domain", ("--method", "analytic")), ("tasks", ("--task", "c", "--object", "sphere"))):
        default = json.loads(run(capsys, cmd, *extra, "--json")[1])
        mine = json.loads(run(capsys, cmd, *extra, *given, "--json")[1])
        if cmd == "domain":
            np.testing.assert_allclose(mine["analytic"]["main"], default["analytic"]["main"], atol=1e-9)
        else:
            assert [r["status"] for r in mine["tasks"]] == [r["status"] for r in default["tasks"]]
            for a, b in zip(mine["tasks"], default["tasks"], strict=True):
                np.testing.assert_allclose(a["final_margin"], b["final_margin"], atol=1e-9)
    data = json.loads(run(capsys, "equilibrium", "--q", *q, "--json")[1])
    np.testing.assert_allclose(data["q"], g.q, atol=1e-12)


# ----------------------------------------------------------------------------- numbers
@pytest.mark.parametrize(
    ("argv", "expected"),
    [
        (("plan", "--rotate", "x", "abc"), "--rotate x: expected a number in deg, got 'abc'"),
        (("plan", "--rotate", "y", "nan"), "--rotate y: expected a finite number in deg, got 'nan'"),
        (("plan", "--rotate", "y", "1e308"), "--rotate y: expected at most 3600 deg in magnitude, got 1e+308 deg"),
        (("plan", "--rotate", "w", "5"), "--rotate: expected an axis x, y or z, got 'w'"),
        (("plan", "--translate", "nan", "0", "0"), "--translate: expected a finite number in mm, got 'nan'"),
        (("plan", "--translate", "1e308", "0", "0"), "--translate: expected at most 1000 mm in magnitude"),
        (("plan", "--translate", "0", "1000.5", "0"), "--translate: expected at most 1000 mm in magnitude"),
        (("plan", "--object", "sphere:1500"), "object: expected a size of at most 1000 mm after ':', got '1500'"),
        (("plan", "--translate", "1", "two", "3"), "--translate: expected a number in mm, got 'two'"),
        (("plan", "--q", *START_DEG[:-1], "x", "--com", "0", "0", "0"), "--q: expected a number in deg, got 'x'"),
        (("plan", "--q", *START_DEG, "--com", "1e308", "0", "0"), "--com: expected at most 10000 mm in magnitude"),
        (("equilibrium", "--q", "inf", *START_DEG[1:]), "--q: expected a finite number in deg, got 'inf'"),
        (("plan", "--object", "sphere:-5"), "object: expected a finite size > 0 mm after ':', got '-5'"),
        (("plan", "--object", "cube:0"), "object: expected a finite size > 0 mm after ':', got '0'"),
        (("hand", "--generate", "x.urdf", "--l2", "-5"), "--l2: expected a length > 0 mm, got -5 mm"),
        (("hand", "--generate", "x.urdf", "--fingertip-radius", "0"), "--fingertip-radius: expected a length > 0 mm"),
        (("hand", "--generate", "x.urdf", "--l2", "1e308"), "--l2: expected at most 10000 mm in magnitude"),
        (("hand", "--tip", "A=A_link4@1e308,0,30"), "--tip A=A_link4@1e308,0,30: expected FINGER=FRAME or"),
        (("hand", "--lock", "A_joint1=1e308"), "--lock A_joint1: expected at most 3600 deg in magnitude"),
        (("hand", "--q", "1e308", *START_DEG[1:]), "--q: expected at most 3600 deg in magnitude"),
    ],
)
def test_bad_numbers_are_one_line_in_the_units_typed(capsys, tmp_path, monkeypatch, argv, expected) -> None:
    monkeypatch.chdir(tmp_path)
    assert one_error(capsys, *argv).startswith(expected)
    assert not (tmp_path / "x.urdf").exists()


def test_usage_errors_are_one_line_with_status_2(capsys) -> None:
    msg = one_error(capsys, "plan", "--solver", "newton", code=2)
    assert "argument --solver: invalid choice: 'newton'" in msg and msg.endswith("(see graspopt plan --help)")
    assert "unrecognized arguments: --bogus" in one_error(capsys, "materials", "--bogus", code=2)
    assert "the following arguments are required: COMMAND" in one_error(capsys, code=2)


# ----------------------------------------------------------------------------- output paths
def plan_fails_if_planned() -> tuple[str, ...]:
    """A plan that would fail at its step 1: a path error must come first (checked before)."""
    return ("plan", "--translate", "200", "0", "0", "--steps", "2")


def test_plot_path_checked_before_planning(capsys, tmp_path) -> None:
    folder = tmp_path / "figs"
    folder.mkdir()
    msg = one_error(capsys, *plan_fails_if_planned(), "--plot", str(folder))
    assert msg == f"--plot: {folder} is a directory; give a file in it, e.g. {folder / 'plan.png'}"
    msg = one_error(capsys, *plan_fails_if_planned(), "--plot", str(tmp_path / "plan"))
    assert msg.startswith("--plot: expected a file name ending in .png or .pdf or .svg, got ")
    assert msg.endswith(f"e.g. {tmp_path / 'plan.png'}")
    assert "expected a file name ending in" in one_error(capsys, *plan_fails_if_planned(), "--plot", "x.txt")
    blocker = tmp_path / "file"
    blocker.write_text("")
    msg = one_error(capsys, *plan_fails_if_planned(), "--plot", str(blocker / "sub" / "p.png"))
    assert msg == f"--plot: cannot write {blocker / 'sub' / 'p.png'}: {blocker} is a file, not a directory"
    (tmp_path / "link").symlink_to("/proc")
    for bad in ("/proc/plan.png", "/proc/self/x.png", "/sys/p.png", str(tmp_path / "link" / "p.png")):
        assert "a kernel file system" in one_error(capsys, *plan_fails_if_planned(), "--plot", bad)
    assert not list(folder.iterdir()) and blocker.read_text() == ""


@pytest.mark.parametrize("suffix", ["png", "svg"])
def test_plot_writes_exactly_the_path_it_prints(capsys, tmp_path, suffix) -> None:
    path = tmp_path / "new" / "deeper" / f"plan.{suffix}"  # missing parents are created
    code, out, err = run(capsys, "plan", "--translate", "0", "0", "3", "--plot", str(path))
    assert code == 0, err
    assert f"figure: {path}\n" in out
    assert path.is_file() and path.stat().st_size > 1000
    assert sorted(p.name for p in path.parent.iterdir()) == [path.name]
    magic = {"png": b"\x89PNG", "pdf": b"%PDF", "svg": b"<?xml"}[suffix]
    assert path.read_bytes()[:5].startswith(magic)


def test_plot_dir_checked_before_planning(capsys, tmp_path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("")
    tasks = ("tasks", "--task", "a", "--object", "sphere", "--material", "ecoflex-00-30")
    assert one_error(capsys, *tasks, "--plot-dir", str(blocker)) == f"--plot-dir: {blocker} is a file; give a directory"
    msg = one_error(capsys, *tasks, "--plot-dir", str(blocker / "sub"))
    assert msg == f"--plot-dir: cannot write {blocker / 'sub'}: {blocker} is a file, not a directory"
    assert "a kernel file system" in one_error(capsys, *tasks, "--plot-dir", "/proc/figs")
    fresh = tmp_path / "a" / "b"
    code, out, err = run(capsys, *tasks, "--plot-dir", str(fresh))
    assert code == 0, err
    assert [p.name for p in fresh.iterdir()] == ["task_a_sphere_ecoflex-00-30.png"]


def test_hand_generate_paths(capsys, tmp_path) -> None:
    msg = one_error(capsys, "hand", "--generate", str(tmp_path))
    assert msg.startswith(f"--generate: {tmp_path} is a directory")
    assert "expected a file name ending in .urdf or .xml" in one_error(capsys, "hand", "--generate", "hand")
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert f"{blocker} is a file, not a directory" in one_error(capsys, "hand", "--generate", str(blocker / "h.urdf"))
    assert "a kernel file system" in one_error(capsys, "hand", "--generate", "/proc/h.urdf")
    path = tmp_path / "new" / "h.urdf"
    code, out, err = run(capsys, "hand", "--generate", str(path))
    assert code == 0 and out == f"wrote {path} (2 fingers)\n"


# ----------------------------------------------------------------------------- materials
def test_custom_material_on_the_command_line(capsys) -> None:
    data = json.loads(run(capsys, "plan", "--material", "E=0.1,mu=0.9", "--translate", "0", "0", "2", "--json")[1])
    assert data["status"] == "ok" and data["material"] == "custom"
    assert data["contact"]["friction_coefficient"] == 0.9
    # Hertz radius at the defaults R = 10 mm, F = m g of a 70 mm PLA sphere, E* = E / (1 - 0.5²)
    r = (3 * 0.2226976 * 9.80665 * 0.010 / (4 * 0.1e6 / 0.75)) ** (1 / 3)
    assert data["contact"]["clearance_radius"] == pytest.approx(r, rel=1e-5)
    assert data["contact"]["clearance_radius"] == pytest.approx(hertz_contact_radius(2.1839, 0.010, 0.1e6, 0.5), 1e-4)
    data = json.loads(run(capsys, "equilibrium", "--material", "r=1.5,mu=0.8,name=my-pad", "--json")[1])
    assert data["material"] == "my-pad" and data["clearance_radius"] == pytest.approx(0.0015)
    assert data["friction_coefficient"] == 0.8
    code, out, _ = run(capsys, "domain", "--method", "analytic", "--material", "r=0,mu=1")
    assert code == 0 and "finger A, custom: analytic" in out
    # the paper's formula (main domain): θ1 = ±(λ + γ0) with γ0 = atan(2r/d) = 0 at r = 0, λ = atan 1 = 45°
    assert "main [-45.00, +45.00] deg" in out


@pytest.mark.parametrize(
    ("spec", "expected"),
    [
        ("mu=0.9", "--material: expected mu=MU with E=MPA or r=MM"),
        ("E=abc,mu=1", "--material e: expected a number in MPa, got 'abc'"),
        ("E=-1,mu=1", "--material E: expected Young's modulus > 0 MPa, got -1 MPa"),
        ("E=1,mu=0", "--material mu: expected a friction coefficient > 0, got 0"),
        ("E=1,mu=1,nu=0.7", "--material nu: expected a Poisson ratio -1 < nu <= 0.5, got 0.7"),
        ("r=-2,mu=1", "--material r: expected a clearance radius >= 0 mm, got -2 mm"),
        ("E=1,mu=1,G=3", "--material: expected a material name or KEY=VALUE pairs"),
        ("E=1,E=2,mu=1", "--material: e given twice"),
        ("E=1,mu=1,name=My Pad", "name: expected lowercase letters"),
        ("granite", "unknown material 'granite'"),
    ],
)
def test_bad_custom_materials(capsys, spec, expected) -> None:
    assert one_error(capsys, "equilibrium", "--material", spec).startswith(expected)


# ----------------------------------------------------------------------------- sim
def test_simulate_a_tiny_object_is_one_line(capsys) -> None:
    pytest.importorskip("mujoco")
    msg = one_error(capsys, "simulate", "--task", "a", "--object", "sphere:1e-3")
    assert msg.startswith("MuJoCo cannot simulate sphere 0.001 mm with a 0.2227 kg mass: mass and inertia")


# ----------------------------------------------------------------------------- JSON
def test_every_json_output_carries_the_versions(capsys) -> None:
    expected = versions()
    assert expected["graspopt_version"] and expected["pinocchio_version"] and expected["casadi_version"]
    import casadi
    import pinocchio

    assert expected["pinocchio_version"] == pinocchio.__version__ and expected["casadi_version"] == casadi.__version__
    fast = {
        "plan": ("--translate", "0", "0", "1"),
        "domain": ("--method", "analytic"),
        "tasks": ("--task", "a", "--object", "sphere", "--material", "ecoflex-00-30", "--steps", "2"),
        "simulate": ("--task", "a"),
    }
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    checked = []
    for name, p in sub.choices.items():
        if not any("--json" in a.option_strings for a in p._actions):
            continue
        if name == "simulate":
            pytest.importorskip("mujoco")
        code, out, err = run(capsys, name, *fast.get(name, ()), "--json")
        assert code == 0, (name, err)
        data = json.loads(out)
        assert {k: data[k] for k in expected} == expected, name
        assert list(data)[:3] == list(expected), name
        checked.append(name)
    assert {"plan", "equilibrium", "domain", "tasks", "materials", "hand"} <= set(checked)


# ----------------------------------------------------------------------------- the parser
def walk(parser: argparse.ArgumentParser, path: str = "graspopt"):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, p in action.choices.items():
                yield from walk(p, f"{path} {name}")
        else:
            yield path, action


def test_every_option_has_help_text() -> None:
    missing = [f"{path} {'/'.join(a.option_strings)}" for path, a in walk(build_parser()) if not a.help]
    assert missing == []


def test_fingers_means_finger_names_everywhere() -> None:
    found = [(path, a) for path, a in walk(build_parser()) if "--fingers" in a.option_strings]
    assert {path for path, _ in found} >= {"graspopt plan", "graspopt domain", "graspopt tasks"}
    for path, a in found:  # finger names (strings), one or more: never a count
        assert a.type is None and (a.nargs == "+" or (isinstance(a.nargs, int) and a.nargs >= 2)), path
        assert "finger" in a.help, path


def test_progress_bar_covers_the_plots(capsys, tmp_path, monkeypatch) -> None:
    seen = []

    def bar(total, label, *, enabled=True):
        seen.append([label, total, 0])

        def tick() -> None:
            seen[-1][2] += 1

        return tick

    monkeypatch.setattr(cli, "progress_bar", bar)
    argv = ("tasks", "--task", "a", "c", "--object", "cube", "--material", "dragon-skin-30")
    assert run(capsys, *argv)[0] == 0
    assert run(capsys, *argv, "--plot-dir", str(tmp_path))[0] == 0
    assert seen == [["tasks", 2, 2], ["tasks", 4, 4]]  # two plans, then two plans and two figures


# ----------------------------------------------------------------------------- the process
def test_in_a_real_process_stderr_is_the_error_line_and_pyplot_stays_unloaded(tmp_path) -> None:
    """Python's default warning filters, the process's own fd 2: stderr is the one error line
    (no RuntimeWarning, no urdfdom log); and plotting neither imports pyplot nor sets a backend."""
    bad = tmp_path / "bad.urdf"
    bad.write_text(
        '<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="revolute">'
        '<parent link="a"/><child link="b"/><axis xyz="0 0 abc"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>'
    )
    png = tmp_path / "p.png"
    code = f"""
import sys, matplotlib
from graspopt.interface.cli import main
before = matplotlib.rcParams._get_backend_or_none()
for argv in (["hand", "--hand", {str(bad)!r}],
             ["plan", "--q", *{START_DEG!r}, "--com", "1e308", "0", "0"],
             ["hand", "--generate", {str(tmp_path / "h.urdf")!r}, "--l2", "1e308"]):
    print(main(argv), file=sys.stderr)
assert main(["plan", "--translate", "0", "0", "2", "--plot", {str(png)!r}, "--cones"]) == 0
assert "matplotlib.pyplot" not in sys.modules, "pyplot imported"
assert matplotlib.rcParams._get_backend_or_none() == before, "backend changed"
"""
    done = subprocess.run(
        [sys.executable, "-W", "default", "-c", code], capture_output=True, text=True, timeout=120, check=False
    )
    lines = done.stderr.splitlines()
    assert done.returncode == 0 and len(lines) == 6, done.stderr
    assert lines[0].startswith(f"graspopt: error: {bad}: joint 'j'") and "'0 0 abc'" in lines[0]
    assert lines[2].startswith("graspopt: error: --com: expected at most 10000 mm")
    assert lines[4].startswith("graspopt: error: --l2: expected at most 10000 mm")
    assert lines[1::2] == ["1", "1", "1"]
    assert png.read_bytes()[:4] == b"\x89PNG" and done.stdout.endswith(f"figure: {png}\n")


def test_no_matplotlib_use_in_the_library() -> None:
    src = Path(cli.__file__).parents[1]
    offenders = [
        str(p.relative_to(src))
        for p in src.rglob("*.py")
        if "matplotlib.use(" in p.read_text() or "import matplotlib.pyplot" in p.read_text()
    ]
    assert offenders == []


def test_library_errors_reaching_the_cli_give_degrees_too(capsys) -> None:
    from graspopt.errors import OutsideJointLimits

    # B_joint4's limits on the prototype, [-120, 20] deg
    msg = str(OutsideJointLimits("B_joint4", math.radians(-125.6), math.radians(-120), math.radians(20)))
    assert "rad (at -125.600 deg, outside [-120.000, 20.000] deg)" in msg
    err = run(capsys, "plan", "--translate", "0", "0", "100")[2]
    assert "(distal angle 1.570796 rad = 90.000 deg)" in err and err.count("\n") == 1
    err = run(capsys, "plan", "--rotate", "x", "30")[2]
    assert "rad ([0.0, 0.0, 0.0] deg)" in err


def test_a_casadi_failure_names_its_residual_in_mm_too(capsys) -> None:
    err = run(capsys, "plan", "--solver", "casadi", "--translate", "0", "0", "200", "--steps", "3")[2]
    assert err.startswith("graspopt: error: stopped at ") and err.count("\n") == 1
    found = re.findall(r"by ([0-9.e+-]+) (m|rad) = ([0-9.e+-]+) (mm|deg)\)", err)
    assert found, err
    for si, unit, shown, _ in found:
        factor = 1e3 if unit == "m" else 180 / math.pi
        assert float(shown) == pytest.approx(factor * float(si), rel=2e-3)


def test_grasp_takes_a_custom_material_and_its_json_names_it(capsys) -> None:
    data = json.loads(run(capsys, "grasp", "--material", "r=1,mu=0.9", "--json")[1])
    assert data["material"] == "custom" and data["graspopt_version"] == versions()["graspopt_version"]
