"""Fig. 11's analogue: the contact track classifies a task, and softer pads have larger patches."""

from __future__ import annotations

import math

import pytest

pytest.importorskip("mujoco")


def test_nominal_task_is_held_and_softer_has_the_larger_patch() -> None:
    from graspopt.sim.stamp import stamp_task

    hard = stamp_task("a", "sphere", "dragon-skin-30")
    soft = stamp_task("a", "sphere", "ecoflex-00-30")
    assert hard.label == soft.label == "held" and not soft.dropped
    for s in soft.fingers.values():
        assert s.pad_travel < s.patch_radius and s.slip < s.patch_radius
        assert s.patch_area == pytest.approx(math.pi * s.patch_radius**2)
    assert soft.fingers["A"].patch_area > 2 * hard.fingers["A"].patch_area


def test_a_dropped_object_escaped() -> None:
    from graspopt.sim.stamp import stamp_task

    # Seed 10100 with a 2 deg servo error drops the sphere in task a (studies/sim_fig11_stamp.py).
    r = stamp_task("a", "sphere", "dragon-skin-30", seed=10_100, servo_std=math.radians(2.0))
    assert r.dropped and r.label == "escaped"
    assert all(s.label == "escaped" and s.lost for s in r.fingers.values())
