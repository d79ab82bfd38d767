"""The simulation builds the hand it is given (issue 13: experiments built the prototype)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from graspopt.contact.materials import DEFAULT_GRIP_FORCE
from graspopt.errors import InvalidInput
from graspopt.model.generator import PROTOTYPE
from graspopt.model.hand import load_hand
from graspopt.model.objects import Sphere
from graspopt.planning.start import initial_grasp

pytest.importorskip("mujoco")

#: A variant the prototype's MuJoCo model cannot stand for: bases 90 mm instead of 150 mm apart.
VARIANT = PROTOTYPE.with_(base_radius=0.045, name="narrow_variant")


def test_load_hand_remembers_generated_parameters() -> None:
    assert load_hand().params == PROTOTYPE
    assert load_hand(VARIANT).params == VARIANT
    assert load_hand("allegro-right").params is None


def test_theta1_drop_simulates_the_hand_it_is_given() -> None:
    from graspopt.sim.experiments import theta1_drop

    # With the prototype's model under the variant's joint angles the pads stand 30 mm off
    # the sphere, which falls while settling; on the variant's own model it is gripped.
    trial = theta1_drop("ecoflex-00-30", +1, hand=load_hand(VARIANT), rate=math.radians(120.0))
    assert not trial.settle_dropped
    assert trial.grip_force == pytest.approx(DEFAULT_GRIP_FORCE, rel=0.3)
    assert trial.angle > math.radians(10.0)


def test_simulated_contacts_are_the_given_hands() -> None:
    from graspopt.sim.model import build_model, hand_parameters

    hand = load_hand(VARIANT)
    grasp = initial_grasp(hand, Sphere())
    sim = build_model(grasp.obj, "ecoflex-00-30", hand_parameters(hand))
    import mujoco

    data = sim.data()
    data.qpos[sim.qpos_adr] = grasp.q
    mujoco.mj_kinematics(sim.model, data)
    fk = hand.contact_points(grasp.q)
    for f in sim.fingers:
        np.testing.assert_allclose(data.site_xpos[sim.contact_sites[f]], fk[f], atol=1e-9)


def test_simulation_refuses_a_hand_it_cannot_build_or_does_not_match() -> None:
    from graspopt.model.objects import Displacement
    from graspopt.planning.planner import plan
    from graspopt.sim.experiments import theta1_drop
    from graspopt.sim.model import build_model
    from graspopt.sim.run import simulate_plan

    with pytest.raises(InvalidInput, match="generated hand"):
        theta1_drop("ecoflex-00-30", +1, finger="index", hand=load_hand("allegro-right"))
    proto = load_hand()
    grasp = initial_grasp(proto, Sphere())
    p = plan(proto, grasp, Displacement(translation=(0.0, 0.0, 0.001)), "ecoflex-00-30")
    other = build_model(grasp.obj, "ecoflex-00-30", VARIANT)
    with pytest.raises(InvalidInput, match="parameters"):
        simulate_plan(p, proto, sim=other)


def test_simulation_refuses_generator_variants_and_locked_hands() -> None:
    from graspopt.sim.model import hand_parameters

    with pytest.raises(InvalidInput, match="mirrored"):
        hand_parameters(load_hand(PROTOTYPE.with_(mirrored=True)))
    assert load_hand(PROTOTYPE.with_(wrist=True), lock=["wrist"]).params is None


def test_perturbation_is_seeded_and_reaches_the_model() -> None:
    from graspopt.sim.model import build_model
    from graspopt.sim.perturb import Perturbation, apply

    hand = load_hand()
    sim = build_model(initial_grasp(hand, Sphere()).obj, "ecoflex-00-30")
    a, b = Perturbation.draw(7, sim), Perturbation.draw(7, sim)
    np.testing.assert_array_equal(a.joint_offset, b.joint_offset)
    assert np.all(np.abs(a.com_offset) <= 0.001) and all(0.9 <= v <= 1.1 for v in a.mu_factor.values())
    apply(sim, a)
    pid = sim.model.pair("A_pad_object").id
    np.testing.assert_allclose(sim.model.pair_friction[pid], np.array(sim.contacts["A"].friction) * a.mu_factor["A"])
    np.testing.assert_array_equal(sim.model.body_ipos[sim.object_body], a.com_offset)
    with pytest.raises(InvalidInput, match="mu_scatter"):
        Perturbation.draw(1, sim, mu_scatter=1.5)
