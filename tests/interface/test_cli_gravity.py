"""``graspopt equilibrium --fingers ... --gravity`` and ``graspopt plan --gravity``."""

from __future__ import annotations

import json

import numpy as np

from graspopt.contact.materials import DEFAULT_OBJECT_MASS, STANDARD_GRAVITY
from graspopt.interface.cli import main


def run_json(capsys, *argv: str) -> dict:  # noqa: ANN001
    code = main([*argv, "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    return json.loads(out)


def test_equilibrium_with_gravity_reports_forces_that_carry_the_weight(capsys) -> None:  # noqa: ANN001
    plain = run_json(capsys, "equilibrium", "--material", "dragon-skin-30")
    loaded = run_json(capsys, "equilibrium", "--material", "dragon-skin-30", "--gravity", "--fingers", "B", "A")
    assert loaded["fingers"] == ["B", "A"] and "forces" in loaded and "forces" not in plain
    np.testing.assert_allclose(np.sum(loaded["forces"], axis=0), [0, 0, DEFAULT_OBJECT_MASS * STANDARD_GRAVITY])
    assert 0 < loaded["margin"] < plain["margin"]
    heavy = run_json(capsys, "equilibrium", "--material", "dragon-skin-30", "--gravity", "--mass", "2.0")
    assert heavy["holds"] is False


def test_equilibrium_refuses_a_bad_mass(capsys) -> None:  # noqa: ANN001
    code = main(["equilibrium", "--gravity", "--mass", "0"])
    _, err = capsys.readouterr()
    assert code == 1 and "mass: expected a finite value > 0" in err


def test_plan_checks_every_step_against_the_weight(capsys) -> None:  # noqa: ANN001
    args = ["plan", "--translate", "0", "0", "5", "--material", "ecoflex-00-30", "--steps", "3"]
    plain, loaded = (run_json(capsys, *args, *extra) for extra in ([], ["--gravity"]))
    assert plain["status"] == loaded["status"] == "ok"
    for a, b in zip(plain["steps"], loaded["steps"], strict=True):  # the weight costs friction
        assert 0 < b["equilibrium"]["margin"] < a["equilibrium"]["margin"]
