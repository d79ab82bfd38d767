"""``graspopt hand`` on real hands, and ``--lock`` / ``--tip`` wherever ``--hand`` is taken."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from graspopt.interface.cli import main
from graspopt.model.generator import HandParameters, write_hand_urdf
from graspopt.model.hand import load_hand

DATA = Path(__file__).resolve().parents[1] / "data"
F5D6 = DATA / "dexmate_f5d6" / "f5d6_right.urdf"
TRIFINGER = DATA / "trifinger_pro" / "trifingerpro.urdf"


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_hand_json_lists_tip_radius_structure_and_contact_points_at_q(capsys) -> None:
    q_deg = [5.0, 20.0, 30.0, -40.0, -5.0, 10.0, 45.0, -30.0]
    code, out, err = run(capsys, "hand", "--q", *map(str, q_deg), "--json")
    assert code == 0, err
    data = json.loads(out)
    hand = load_hand("prototype")
    expected = hand.contact_points(np.radians(q_deg))
    assert data["q"] == pytest.approx(np.radians(q_deg).tolist())
    for f in data["fingers"]:
        assert f["tip_radius"] == 0.010 and f["structure"] == "closed form" and f["mimic_joints"] == []
        assert f["contact_point"] == pytest.approx(expected[f["name"]].tolist(), abs=1e-15)


def test_hand_table_of_a_mimic_hand_names_the_nlp_and_the_mimic_joints(capsys) -> None:
    code, out, err = run(capsys, "hand", "--hand", str(F5D6))
    assert code == 0, err
    assert "R_ff_j1 (R_ff_j2 mimic)" in out and "11.87" in out
    assert "NLP (joint 'R_ff_j1' ends a chain of 1 joints" in out


def test_hand_lock_in_degrees_and_wrong_q_length(capsys, tmp_path) -> None:
    path = write_hand_urdf(tmp_path / "wrist.urdf", HandParameters(wrist=True))
    code, _, err = run(capsys, "hand", "--hand", str(path))
    assert code == 1 and "--lock wrist=0" in err and err.count("\n") == 1
    code, out, err = run(capsys, "hand", "--hand", str(path), "--lock", "wrist=30", "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data["locked"] == {"wrist": pytest.approx(math.radians(30))} and data["nq"] == 8
    hand = load_hand(path, lock={"wrist": math.radians(30)})
    assert data["fingers"][0]["contact_point"] == pytest.approx(hand.contact_points(hand.neutral())["A"].tolist())
    code, _, err = run(capsys, "hand", "--hand", str(path), "--lock", "wrist=abc")
    assert code == 1 and "--lock wrist=abc: expected NAME or NAME=DEG" in err
    code, _, err = run(capsys, "hand", "--q", "1", "2")
    assert code == 1 and "q: expected shape (8,)" in err


def test_tip_names_the_fingertips_and_takes_an_offset_in_mm(capsys, tmp_path) -> None:
    code, _, err = run(capsys, "hand", "--hand", str(TRIFINGER))
    assert code == 1 and "--tip finger_tip_link_0=finger_tip_link_0" in err
    tips = [f"--tip=f{k}=finger_tip_link_{k}" for k in (0, 120, 240)]
    code, out, err = run(capsys, "hand", "--hand", str(TRIFINGER), *tips, "--json")
    assert code == 0, err
    assert [f["name"] for f in json.loads(out)["fingers"]] == ["f0", "f120", "f240"]
    path = write_hand_urdf(tmp_path / "tip.urdf", HandParameters(tip_on_joint=True))
    code, out, err = run(capsys, "hand", "--hand", str(path), "--tip", "A=A_link4@0,0,30", "--tip", "B=B_link4@0,0,30")
    assert code == 0, err
    assert "A_contact" in out
    code, _, err = run(capsys, "hand", "--hand", str(path), "--tip", "A=A_link4@0,30")
    assert code == 1 and "expected FINGER=FRAME or FINGER=LINK@X,Y,Z [mm]" in err


@pytest.mark.parametrize(
    ("command", "extra"),
    [("plan", ["--translate", "1", "0", "0"]), ("equilibrium", []), ("domain", ["--method", "analytic"])],
)
def test_lock_is_taken_wherever_hand_is(capsys, tmp_path, command: str, extra: list[str]) -> None:
    path = write_hand_urdf(tmp_path / "wrist.urdf", HandParameters(wrist=True))
    code, _, err = run(capsys, command, "--hand", str(path), "--lock", "nope", *extra)
    assert (
        code == 1
        and err.startswith("graspopt: error: lock: joint 'nope' not found; available: A_joint1")
        and "wrist" in err
    )
    # the prototype on a wrist locked at 0 is the prototype
    code, locked, err = run(capsys, command, "--hand", str(path), "--lock", "wrist", *extra, "--json")
    assert code == 0, err
    code, proto, err = run(capsys, command, *extra, "--json")
    assert code == 0, err
    a, b = json.loads(locked), json.loads(proto)
    if command == "plan":
        a, b = [s["q"] for s in a["steps"]], [s["q"] for s in b["steps"]]
    elif command == "domain":
        a, b = a["analytic"]["main"] + a["analytic"]["sub"], b["analytic"]["main"] + b["analytic"]["sub"]
    else:
        a, b = a["q"], b["q"]
    assert np.allclose(a, b, atol=1e-12)
