"""The ``graspopt`` command line, in-process (capsys) and once as ``python -m graspopt``."""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from graspopt.contact.materials import materials, resolve_contact
from graspopt.interface.cli import main
from graspopt.model.hand import load_hand
from graspopt.model.objects import Sphere
from graspopt.planning.domain import analytic_domain
from graspopt.planning.start import initial_grasp

KNOWN = "dragon-skin-30, ecoflex-00-30, ecoflex-00-50"


@pytest.fixture(scope="module")
def start(hand):
    return initial_grasp(hand, Sphere(diameter=0.070))


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def run_json(capsys, *argv: str) -> dict:
    code, out, err = run(capsys, *argv, "--json")
    assert code == 0, err
    assert err == ""
    assert out.count("\n") == 1  # one JSON object on one line
    return json.loads(out)


def is_vec(v: object, n: int = 3) -> bool:
    return isinstance(v, list) and len(v) == n and all(isinstance(x, float) and math.isfinite(x) for x in v)


# ----------------------------------------------------------------------------- plan
def test_plan_json_has_the_documented_fields(capsys, hand, start) -> None:
    data = run_json(
        capsys,
        "plan",
        "--material",
        "dragon-skin-30",
        "--translate",
        "5",
        "0",
        "2",
        "--rotate",
        "y",
        "3",
        "--steps",
        "4",
    )
    urdf = Path(data["urdf"])
    assert urdf.is_absolute() and urdf.is_file() and urdf.name == "two_finger_hand.urdf"
    assert data["joint_names"] == list(hand.joint_names)
    assert data["contact_frames"] == {"A": "A_contact", "B": "B_contact"}
    assert data["object"]["kind"] == "sphere" and data["object"]["size"] == pytest.approx(0.070)
    np.testing.assert_allclose(data["object"]["com"], start.com, atol=1e-12)
    np.testing.assert_allclose(data["initial_q"], start.q, atol=1e-12)
    assert data["status"] == "ok" and data["failed_step"] is None and data["reason"] is None
    assert data["material"] == "dragon-skin-30" and data["solver"] == "closed-form" and data["n_steps"] == 4
    # mm and degrees on the command line, SI in the JSON
    np.testing.assert_allclose(data["displacement"]["translation"], [0.005, 0.0, 0.002], atol=1e-15)
    np.testing.assert_allclose(data["displacement"]["rotation_vector"], [0.0, math.radians(3), 0.0], atol=1e-15)
    assert set(data["theta1_domain"]) == {"A", "B"}
    assert len(data["steps"]) == 4
    model = hand.model
    pdata = model.createData()
    for k, s in enumerate(data["steps"], start=1):
        assert s["index"] == k and s["fraction"] == pytest.approx(k / 4)
        assert is_vec(s["q"], hand.nq) and is_vec(s["com"])
        assert set(s["targets"]) == set(s["contacts"]) == set(s["beta_error"]) == {"A", "B"}
        pin.framesForwardKinematics(model, pdata, np.array(s["q"]))
        for f, frame in data["contact_frames"].items():
            assert is_vec(s["targets"][f]) and is_vec(s["contacts"][f])
            fk = pdata.oMf[model.getFrameId(frame)].translation
            np.testing.assert_allclose(s["contacts"][f], fk, atol=1e-12)
            np.testing.assert_allclose(s["targets"][f], fk, atol=1e-9)
            assert isinstance(s["beta_error"][f], float) and abs(s["beta_error"][f]) <= 1e-9
            assert isinstance(s["theta1_in_domain"][f], bool)
            assert s["branch"][f] is None or (isinstance(s["branch"][f], list) and len(s["branch"][f]) == 2)
        assert s["equilibrium"]["holds"] is True
        assert isinstance(s["equilibrium"]["margin"], float) and s["equilibrium"]["margin"] > 0
    np.testing.assert_allclose(
        data["steps"][-1]["com"], np.array(data["object"]["com"]) + [0.005, 0.0, 0.002], atol=1e-15
    )


def test_plan_table_by_default(capsys) -> None:
    code, out, err = run(capsys, "plan", "--object", "cube:70", "--translate", "0", "0", "3")
    assert code == 0 and err == ""
    assert "cube 70 mm" in out and "3/3 steps, ok" in out and "A_joint1 [deg]" in out


def test_plan_unreachable_exits_1_naming_the_step_and_distance(capsys) -> None:
    code, out, err = run(capsys, "plan", "--translate", "200", "0", "0", "--steps", "40")
    assert code == 1
    lines = err.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("graspopt: error: stopped at ")
    assert "% of the motion (step " in lines[0]
    assert re.search(r"40 nominal steps\) and failed \((work-cap|workspace-edge)\): finger '", lines[0]), lines[0]
    assert "mm outside the workspace" in lines[0]
    # --json still prints the (failed) plan for machines
    code, out, err = run(capsys, "plan", "--translate", "200", "0", "0", "--steps", "40", "--json")
    assert code == 1
    data = json.loads(out)
    assert data["status"] == "failed" and data["failed_step"] == len(data["steps"]) + 1
    assert "mm outside the workspace" in data["reason"]
    assert data["stopped_because"] in ("work-cap", "workspace-edge") and data["failed_attempts"] >= 1


def test_unknown_material_exits_1_listing_the_known_ones(capsys) -> None:
    for cmd in ("plan", "equilibrium", "domain"):
        extra = ("--method", "analytic") if cmd == "domain" else ()
        code, out, err = run(capsys, cmd, "--material", "granite", *extra)
        assert code == 1 and out == ""
        assert err == f"graspopt: error: unknown material 'granite'; known materials: {KNOWN}\n"


def test_unreadable_urdf_exits_1(capsys, tmp_path) -> None:
    missing = tmp_path / "nope.urdf"
    code, out, err = run(capsys, "plan", "--hand", str(missing))
    assert code == 1 and out == ""
    assert err.count("\n") == 1 and err.startswith(f"graspopt: error: no URDF file at {missing}")
    garbage = tmp_path / "garbage.urdf"
    garbage.write_text("<robot name='x'><link name='a'>")
    code, out, err = run(capsys, "hand", "--hand", str(garbage))
    assert code == 1 and err.startswith(f"graspopt: error: {garbage}: not well-formed XML")
    assert err.count("\n") == 1


def test_bad_rotate_axis_and_object_exit_1(capsys) -> None:
    code, _, err = run(capsys, "plan", "--rotate", "w", "5")
    assert code == 1 and err == "graspopt: error: --rotate: expected an axis x, y or z, got 'w'\n"
    code, _, err = run(capsys, "plan", "--object", "ball:70")
    assert code == 1 and "object: expected 'sphere:SIZE_MM' or 'cube:SIZE_MM'" in err


def test_usage_errors_exit_2(capsys) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["plan", "--solver", "newton"])
    assert exc.value.code == 2
    assert "invalid choice: 'newton'" in capsys.readouterr().err


def test_plan_plot_writes_a_png(capsys, tmp_path) -> None:
    png = tmp_path / "plan.png"
    code, out, err = run(capsys, "plan", "--translate", "0", "0", "5", "--plot", str(png))
    assert code == 0, err
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert f"figure: {png}" in out


# ----------------------------------------------------------------------------- other commands
def test_tasks_json(capsys) -> None:
    data = run_json(capsys, "tasks", "--task", "a", "c", "--object", "cube", "--material", "ecoflex-00-50")
    rows = data["tasks"]
    assert [(r["task"], r["object"], r["material"]) for r in rows] == [
        ("a", "cube", "ecoflex-00-50"),
        ("c", "cube", "ecoflex-00-50"),
    ]
    for r in rows:
        assert r["status"] == "ok" and r["holds_throughout"] is True
        np.testing.assert_allclose(r["planned"]["translation"], r["commanded"]["translation"], atol=1e-9)
        np.testing.assert_allclose(r["planned"]["rotation_vector"], r["commanded"]["rotation_vector"], atol=1e-9)
        assert r["max_contact_error"] <= 1e-9 and r["max_beta_error"] <= 1e-9 and r["min_margin"] > 0
    np.testing.assert_allclose(rows[0]["commanded"]["translation"], [0.020, 0.0, 0.0])
    np.testing.assert_allclose(rows[1]["commanded"]["rotation_vector"], [0.0, math.radians(15), 0.0])


def test_tasks_table(capsys) -> None:
    code, out, err = run(capsys, "tasks", "--task", "d", "--object", "sphere", "--material", "dragon-skin-30")
    assert code == 0 and err == ""
    assert "T~z [mm]" in out and "R~y [deg]" in out and "8.86" in out and "15.8" in out


def test_equilibrium_json(capsys, hand, start) -> None:
    data = run_json(capsys, "equilibrium", "--material", "ecoflex-00-30")
    np.testing.assert_allclose(data["q"], start.q, atol=1e-12)
    assert data["fingers"] == ["A", "B"] and data["material"] == "ecoflex-00-30"
    contact = resolve_contact("ecoflex-00-30")
    assert data["clearance_radius"] == pytest.approx(contact.clearance_radius)
    assert data["friction_coefficient"] == pytest.approx(contact.friction_coefficient)
    assert data["holds"] is True and data["margin"] > 0
    assert data["holding_lines"] == list(range(16))
    # --q in degrees, Pinocchio order
    deg = [0.0, 10.0, 40.0, -50.0, 0.0, 10.0, 40.0, -50.0]
    data = run_json(capsys, "equilibrium", "--q", *map(str, deg))
    np.testing.assert_allclose(data["q"], np.radians(deg), atol=1e-15)


def test_equilibrium_bad_q_exits_1(capsys) -> None:
    code, _, err = run(capsys, "equilibrium", "--q", "0", "0", "0")
    assert code == 1 and err.startswith("graspopt: error: q: expected shape (8,)")


def test_domain_analytic_json(capsys, hand, start) -> None:
    data = run_json(capsys, "domain", "--method", "analytic", "--material", "ecoflex-00-50", "--finger", "B")
    assert data["finger"] == "B" and data["material"] == "ecoflex-00-50" and data["continuation"] is None
    dom = analytic_domain(hand, start, "ecoflex-00-50", "B")
    for key in ("sub", "main"):
        lo, hi = data["analytic"][key]
        assert lo < 0 < hi
        np.testing.assert_allclose([lo, hi], getattr(dom, key), atol=1e-12)
    np.testing.assert_allclose(
        data["analytic"]["main"], np.radians([-38.0, 38.0]), atol=1e-9
    )  # Table I, μ fitted to it


def test_materials_json(capsys) -> None:
    data = run_json(capsys, "materials")
    names = [m["name"] for m in data["materials"]]
    assert names == [m.name for m in materials()]
    for row in data["materials"]:
        contact = resolve_contact(row["name"])
        assert row["clearance_radius"] == pytest.approx(contact.clearance_radius)
        assert row["friction_coefficient"] == pytest.approx(contact.friction_coefficient)
        assert row["friction_angle"] == pytest.approx(math.atan(contact.friction_coefficient))
        assert set(row["sources"]) >= {"friction_coefficient", "clearance_radius", "youngs_modulus"}


def test_materials_table(capsys) -> None:
    code, out, _ = run(capsys, "materials")
    assert code == 0 and "Sources:" in out and "Shore 00-30" in out


def test_hand_json(capsys, hand) -> None:
    data = run_json(capsys, "hand")
    assert Path(data["urdf"]).is_absolute() and Path(data["urdf"]).is_file()
    assert data["nq"] == 8 and data["joint_names"] == list(hand.joint_names)
    assert [f["name"] for f in data["fingers"]] == ["A", "B"]
    assert all(f["closed_form"] is True for f in data["fingers"])
    assert data["fingers"][0]["joints"] == ["A_joint1", "A_joint2", "A_joint3", "A_joint4"]
    allegro = run_json(capsys, "hand", "--hand", "allegro-right")
    closed = {f["name"]: f["closed_form"] for f in allegro["fingers"]}
    assert closed == {"index": True, "middle": True, "ring": True, "thumb": False}


def test_hand_generate(capsys, tmp_path) -> None:
    path = tmp_path / "three.urdf"
    code, out, err = run(capsys, "hand", "--generate", str(path), "--n-fingers", "3", "--l2", "60")
    assert code == 0, err
    assert out == f"wrote {path.resolve()} (3 fingers)\n"
    h = load_hand(path)
    assert [f.name for f in h.fingers] == ["A", "B", "C"]
    assert all(h.is_paper_structured(f) for f in h.fingers)
    # --l2 is in mm: joint 2 to joint 3 is 60 mm at zero angles
    data = h.model.createData()
    pin.forwardKinematics(h.model, data, np.zeros(h.nq))
    j2, j3 = (data.oMi[h.model.getJointId(n)].translation for n in ("A_joint2", "A_joint3"))
    assert float(np.linalg.norm(j3 - j2)) == pytest.approx(0.060, abs=1e-12)


def test_hand_generate_bad_parameters_exit_1(capsys, tmp_path) -> None:
    code, _, err = run(capsys, "hand", "--generate", str(tmp_path / "x.urdf"), "--n-fingers", "1")
    assert code == 1 and err.startswith("graspopt: error: n_fingers: expected an integer >= 2, got 1")


def test_python_dash_m_entry_point() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "graspopt", "hand"], capture_output=True, text=True, timeout=60, check=False
    )
    assert done.returncode == 0, done.stderr
    assert "A_contact" in done.stdout and "B_contact" in done.stdout and "(8 joints)" in done.stdout


def test_tasks_plot_dir_writes_one_png_per_task(capsys, tmp_path) -> None:
    code, out, err = run(
        capsys, "tasks", "--task", "c", "--object", "cube", "--material", "dragon-skin-30", "--plot-dir", str(tmp_path)
    )
    assert code == 0, err
    pngs = sorted(tmp_path.glob("*.png"))
    assert len(pngs) == 1 and pngs[0].read_bytes()[:4] == b"\x89PNG"
    assert f"figures in {tmp_path}" in out


# ----------------------------------------------------------------------------- grasp (synthesis)
def test_grasp_json_gives_q_com_contacts_margin_and_fk_agrees(capsys, allegro) -> None:
    data = run_json(capsys, "grasp", "--hand", "allegro-right", "--object", "sphere:60", "--fingers", "index", "thumb")
    assert data["joint_names"] == list(allegro.joint_names) and len(data["q"]) == allegro.nq
    assert data["fingers"] == ["index", "thumb"] and data["margin"] > 0 and is_vec(data["object"]["com"])
    fk = allegro.contact_points(np.array(data["q"]))  # the printed q puts the contacts where printed
    for f in data["fingers"]:
        np.testing.assert_allclose(fk[f], data["contacts"][f], atol=1e-12)
        assert abs(np.linalg.norm(fk[f] - np.array(data["object"]["com"])) - 0.030) <= 1e-8
    assert set(data["theta1_domain"]) == {"index"}  # the closed-form finger


def test_grasp_of_an_impossible_object_exits_1_with_what_to_change(capsys) -> None:
    code, out, err = run(capsys, "grasp", "--hand", "allegro-right", "--object", "sphere:500")
    assert code == 1 and out == ""
    assert err.startswith("graspopt: error: no grasp found") and "too big: make it smaller than" in err


def test_plan_without_q_synthesises_the_grasp_on_any_hand(capsys) -> None:
    data = run_json(capsys, "plan", "--hand", "allegro-right", "--object", "sphere:60", "--translate", "0", "-2", "0")
    assert data["status"] == "ok" and data["fraction_reached"] == 1.0 and data["solver"] == "casadi"
    assert {s["redundancy"] for s in data["steps"]} <= {"fixed-beta", "min-beta-change"}
