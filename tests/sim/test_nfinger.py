"""A joint of a generated three-finger hand swept in MuJoCo until the sphere drops."""

from __future__ import annotations

import math

import numpy as np
import pytest

from graspopt import HandParameters
from graspopt.errors import InvalidInput

pytest.importorskip("mujoco")

from graspopt.sim.nfinger import joint_drop  # noqa: E402


def test_turning_one_yaw_joint_drops_the_sphere_and_records_the_sweep() -> None:
    params = HandParameters(name="ring3", n_fingers=3)
    hand, sweep = joint_drop(params, "dragon-skin-30", joint=0, direction=1)
    assert sweep.dropped and not sweep.settle_dropped
    assert 0.0 < sweep.angle < hand.upper[hand.finger("A").q_indices[0]]
    k = len(sweep.changes)
    assert sweep.q.shape == (k, hand.nq) and sweep.pad_force.shape == (k, 3)
    assert np.all(np.diff(sweep.changes) > 0) and sweep.changes[0] == 0.0
    assert np.all(sweep.pad_force[0] > 0.5)  # every pad squeezes after settling
    assert math.isclose(float(sweep.q[-1, 0] - sweep.q[0, 0]), float(sweep.changes[-1]), abs_tol=1e-12)
    assert sweep.q_measured.shape == sweep.q.shape and sweep.com_path.shape == (k, 3) and sweep.gravity
    assert np.abs(sweep.q_measured - sweep.q).max() < 0.05  # the servos follow, pressed by the contacts


def test_bad_sweeps_are_refused() -> None:
    params = HandParameters(name="ring3", n_fingers=3)
    with pytest.raises(InvalidInput, match="direction"):
        joint_drop(params, "dragon-skin-30", direction=0)
    with pytest.raises(InvalidInput, match="joint: expected 0..3"):
        joint_drop(params, "dragon-skin-30", joint=4)
