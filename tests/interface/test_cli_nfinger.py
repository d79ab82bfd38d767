"""`graspopt grasp --fingers A B C [D]` and `graspopt plan` with a synthesised three-finger grasp."""

from __future__ import annotations

import json

import numpy as np

import graspopt as go
from graspopt.interface.cli import main

TRIPOD = ["index", "middle", "thumb"]


def _json(capsys, *argv: str) -> dict:
    code = main([*argv, "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    return json.loads(out)


def test_grasp_takes_three_fingers_and_fk_puts_them_on_the_sphere(capsys, allegro) -> None:
    data = _json(capsys, "grasp", "--hand", "allegro-right", "--object", "sphere:60", "--fingers", *TRIPOD)
    assert data["fingers"] == TRIPOD and data["margin"] >= 0.0
    q, com = np.array(data["q"]), np.array(data["object"]["com"])
    fk = allegro.contact_points(q)
    for f in TRIPOD:
        np.testing.assert_allclose(fk[f], data["contacts"][f], atol=1e-12)
        assert abs(np.linalg.norm(fk[f] - com) - 0.030) <= 1e-8
    assert go.equilibrium(allegro, q, "ecoflex-00-30", fingers=TRIPOD).holds


def test_grasp_with_a_finger_named_twice_exits_1_naming_it(capsys) -> None:
    code = main(["grasp", "--hand", "allegro-right", "--object", "sphere:60", "--fingers", "index", "index", "thumb"])
    _, err = capsys.readouterr()
    assert code == 1 and "'index' more than once" in err


def test_plan_with_a_synthesised_tripod_completes_and_holds_every_step(capsys, allegro) -> None:
    argv = [
        "plan",
        "--hand",
        "allegro-right",
        "--object",
        "sphere:60",
        "--fingers",
        *TRIPOD,
        "--translate",
        "0",
        "0",
        "2",
    ]
    data = _json(capsys, *argv)
    assert data["status"] == "ok" and data["fraction_reached"] == 1.0
    for s in data["steps"]:
        assert go.equilibrium(allegro, np.array(s["q"]), "ecoflex-00-30", fingers=TRIPOD).holds
