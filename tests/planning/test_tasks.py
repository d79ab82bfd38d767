"""The paper's four tasks (Fig. 10, Table III) on the prototype: every object, every material."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from graspopt.contact.materials import materials
from graspopt.interface.report import achieved_motion, task_rows
from graspopt.model.objects import Cube, Displacement, Sphere
from graspopt.planning.tasks import PAPER_TABLE_III, TASKS, run_task, run_tasks

from helpers import MATERIALS, rodrigues

OBJECTS = ("sphere", "cube")
DEG = math.pi / 180


@pytest.fixture(scope="module")
def results(hand):
    return run_tasks(hand, list(TASKS), OBJECTS, MATERIALS)


def test_the_tasks_are_the_papers() -> None:
    """model.md, "Manipulation tasks": (a) 20 mm x, (b) 15 mm z, (c) 15° y, (d) 15° y + 10 mm z."""
    expected = {
        "a": ((0.020, 0.0, 0.0), (0.0, 0.0, 0.0)),
        "b": ((0.0, 0.0, 0.015), (0.0, 0.0, 0.0)),
        "c": ((0.0, 0.0, 0.0), (0.0, 15 * DEG, 0.0)),
        "d": ((0.0, 0.0, 0.010), (0.0, 15 * DEG, 0.0)),
    }
    assert set(TASKS) == set(expected) == set(PAPER_TABLE_III)
    for name, (t, w) in expected.items():
        np.testing.assert_allclose(TASKS[name].displacement.translation, t, atol=1e-15)
        np.testing.assert_allclose(TASKS[name].displacement.rotation_vector, w, atol=1e-15)
    assert {m.name for m in materials()} >= set(MATERIALS)


def test_every_combination_is_planned(results) -> None:
    assert len(results) == 4 * 2 * 3
    assert [(r.task.name, r.object_name, r.material) for r in results] == [
        (t, o, m) for t in "abcd" for o in OBJECTS for m in MATERIALS
    ]
    for r in results:
        assert r.plan.status == "ok", (r.task.name, r.object_name, r.material, r.plan.reason)
        assert len(r.plan.steps) == r.plan.n_steps


def test_planned_motion_meets_the_target(hand, results) -> None:
    for r in results:
        p, g = r.plan, r.plan.grasp
        trans, rot = achieved_motion(p)
        np.testing.assert_allclose(trans, r.task.displacement.translation, atol=1e-9)
        np.testing.assert_allclose(rot, r.task.displacement.rotation_vector, atol=1e-9)
        # and independently: Pinocchio FK of the final joints puts each contact where the
        # object carries it (Rodrigues written here).
        data = hand.model.createData()
        pin.framesForwardKinematics(hand.model, data, p.final_q)
        R, t = rodrigues(r.task.displacement.rotation_vector), r.task.displacement.translation
        for f in g.fingers:
            target = g.com + R @ (g.contacts[f] - g.com) + t
            got = data.oMf[hand.model.getFrameId(hand.finger(f).contact_frame)].translation
            np.testing.assert_allclose(got, target, atol=1e-9)
            assert max(abs(s.beta_error[f]) for s in p.steps) <= 1e-9


def test_joint_limits_and_equilibrium_throughout(hand, results) -> None:
    for r in results:
        for s in r.plan.steps:
            assert hand.within_limits(s.q).all(), (r.task.name, r.object_name, r.material, s.index)
            assert bool(s.equilibrium.holds), (r.task.name, r.object_name, r.material, s.index)
            assert float(s.equilibrium.margin) > 0.0
        assert r.plan.holds_throughout


def test_objects_and_starts(results) -> None:
    for r in results:
        obj = r.plan.grasp.obj
        assert isinstance(obj, Sphere if r.object_name == "sphere" else Cube)
        assert obj.half_width == pytest.approx(0.035, abs=1e-15)


def test_task_rows_report_the_plans(results) -> None:
    rows = task_rows(results)
    assert len(rows) == len(results)
    for row, r in zip(rows, results, strict=True):
        assert row["status"] == "ok" and row["holds_throughout"] is True
        np.testing.assert_allclose(row["planned"]["translation"], r.task.displacement.translation, atol=1e-9)
        np.testing.assert_allclose(row["planned"]["rotation_vector"], r.task.displacement.rotation_vector, atol=1e-9)
        assert row["max_contact_error"] <= 1e-9 and row["max_beta_error"] <= 1e-9
        assert row["min_margin"] > 0.0 and row["final_margin"] >= row["min_margin"]


def test_run_task_takes_objects_and_tasks(hand) -> None:
    task = TASKS["b"]
    custom = type(task)("b-small", "translate 2 mm along z", Displacement(translation=(0.0, 0.0, 0.002)))
    r = run_task(hand, custom, Sphere(diameter=0.060), "ecoflex-00-30", steps=2)
    assert r.plan.ok and r.object_name == "sphere 60 mm" and r.material == "ecoflex-00-30"
    assert len(r.plan.steps) == 2
