"""The clearance pads: joints that bound the pad's travel by r, and grasps that hold or escape with them."""

from __future__ import annotations

import math

import pytest

pytest.importorskip("mujoco")

from graspopt.contact.materials import materials, resolve_contact  # noqa: E402
from graspopt.errors import InvalidInput  # noqa: E402
from graspopt.model.objects import Sphere  # noqa: E402
from graspopt.sim.model import SimSettings, build_model  # noqa: E402


@pytest.mark.parametrize("material", [m.name for m in materials()])
def test_slide_and_ball_ranges_are_the_clearance(material: str) -> None:
    import mujoco

    contact = resolve_contact(material)
    r, big_r = contact.clearance_radius, 0.01  # the prototype's fingertip radius
    e, nu = contact.material.youngs_modulus, contact.material.poisson_ratio
    # Mindlin, written out: k_t = 8 a G / (2 - nu), G = E / (2 (1 + nu)).
    k_t = 8.0 * r * e / (2.0 * (1.0 + nu) * (2.0 - nu))
    slide = build_model(Sphere(), material, settings=SimSettings(pad="slide"))
    ball = build_model(Sphere(), material, settings=SimSettings(pad="ball"))
    for f in slide.fingers:
        for t in ("t1", "t2"):
            j = slide.model.joint(f"{f}_pad_{t}")
            assert j.type[0] == mujoco.mjtJoint.mjJNT_SLIDE
            assert tuple(j.range) == pytest.approx((-r, r), rel=1e-12)
            assert j.stiffness[0] == pytest.approx(k_t, rel=1e-12)
        j = ball.model.joint(f"{f}_pad_ball")
        assert j.type[0] == mujoco.mjtJoint.mjJNT_BALL
        assert tuple(j.range) == pytest.approx((0.0, r / big_r), rel=1e-12)
        assert j.stiffness[0] == pytest.approx(k_t * big_r**2, rel=1e-12)
        # The pads hang on their own bodies; the slide pad keeps the capsule, the ball pad is the sphere.
        assert slide.model.geom_type[slide.pad_geoms[f]] == mujoco.mjtGeom.mjGEOM_CAPSULE
        assert ball.model.geom_type[ball.pad_geoms[f]] == mujoco.mjtGeom.mjGEOM_SPHERE
        assert slide.model.geom_bodyid[slide.pad_geoms[f]] == slide.model.body(f"{f}_pad_body").id


def test_capsule_is_the_default_and_has_no_pad_joint() -> None:
    sim = build_model(Sphere(), "dragon-skin-30")
    assert sim.settings.pad == "capsule"
    assert not [sim.model.joint(i).name for i in range(sim.model.njnt) if "pad" in sim.model.joint(i).name]
    with pytest.raises(InvalidInput, match="capsule, slide, ball"):
        SimSettings(pad="spring")


def test_slide_pad_holds_inside_the_cone_and_lets_go_outside() -> None:
    from graspopt.sim.agreement import random_case

    # Seeds of studies/sim_agreement.py: 50002 is 25 deg inside the cones, 50004 13 deg outside.
    held = random_case(50_002, "ecoflex-00-30", pad="slide")
    assert held.predicted_holds and math.degrees(held.margin) > 20 and not held.escaped
    lost = random_case(50_004, "ecoflex-00-30", pad="slide")
    assert not lost.predicted_holds and math.degrees(lost.margin) < -10 and lost.escaped
    assert held.pad == lost.pad == "slide"
