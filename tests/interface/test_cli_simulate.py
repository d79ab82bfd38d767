"""``graspopt simulate`` with any displacement and any generated hand (issue 13 §3)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from graspopt.interface.cli import main

mujoco = pytest.importorskip("mujoco")


def quat(rotvec: np.ndarray) -> np.ndarray:
    """wxyz quaternion of a rotation vector, by MuJoCo (not Pinocchio, which the code uses)."""
    angle = float(np.linalg.norm(rotvec))
    q = np.array([1.0, 0.0, 0.0, 0.0])
    if angle > 0:
        mujoco.mju_axisAngle2Quat(q, rotvec / angle, angle)
    return q


def test_simulate_any_displacement_reports_the_full_error(capsys) -> None:
    code = main(["simulate", "--translate", "0", "6", "0", "--rotate", "z", "4", "--steps", "6", "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    (r,) = json.loads(out)["tasks"]
    cmd_t, cmd_w = (np.array(r["commanded"][k]) for k in ("translation", "rotation_vector"))
    got_t, got_w = (np.array(r["achieved"][k]) for k in ("translation", "rotation_vector"))
    np.testing.assert_allclose(cmd_t, [0.0, 0.006, 0.0], atol=1e-12)
    np.testing.assert_allclose(r["error"]["translation"], got_t - cmd_t, atol=1e-15)
    # Rotation error R_got R_cmd^T, recomposed with MuJoCo's quaternions.
    inv, rel, vec = np.zeros(4), np.zeros(4), np.zeros(3)
    mujoco.mju_negQuat(inv, quat(cmd_w))
    mujoco.mju_mulQuat(rel, quat(got_w), inv)
    mujoco.mju_quat2Vel(vec, rel if rel[0] >= 0 else -rel, 1.0)
    np.testing.assert_allclose(r["error"]["rotation_vector"], vec, atol=1e-9)
    # The uncommanded part is perpendicular to the command and what is left of the motion.
    unc = np.array(r["uncommanded"]["translation"])
    assert abs(unc @ cmd_t) < 1e-15
    np.testing.assert_allclose(unc + (got_t @ cmd_t) / (cmd_t @ cmd_t) * cmd_t, got_t, atol=1e-15)
    assert r["achieved_percent"]["translation"] == pytest.approx(100 * (got_t @ cmd_t) / (cmd_t @ cmd_t))
    assert 80 < r["achieved_percent"]["rotation"] < 120 and not r["dropped"]


def test_simulate_refuses_a_hand_it_cannot_build(capsys) -> None:
    code = main(["simulate", "--hand", "allegro-right", "--translate", "0", "5", "0"])
    _, err = capsys.readouterr()
    assert code == 1 and "generated hand" in err
