"""The Allegro in MuJoCo from its own URDF (sim.urdf_hand), against the planner's Pinocchio model."""

from __future__ import annotations

import numpy as np
import pytest

from graspopt import HandParameters, Sphere, load_hand
from graspopt.errors import InvalidInput

mujoco = pytest.importorskip("mujoco")

from graspopt.sim.model import SimSettings  # noqa: E402
from graspopt.sim.run import Simulation  # noqa: E402
from graspopt.sim.urdf_hand import build_hand_model, squeezed_contacts  # noqa: E402


@pytest.fixture(scope="module")
def allegro():  # noqa: ANN201
    hand = load_hand("allegro-right")
    return hand, build_hand_model(hand, Sphere(diameter=0.06, com=(0.3, 0.0, 0.0)), "ecoflex-00-30")


def test_mujocos_kinematics_is_pinocchios(allegro) -> None:  # noqa: ANN001
    hand, sim = allegro
    assert sim.joint_names == hand.joint_names and sim.params is None
    data = sim.data()
    rng = np.random.default_rng(11)
    for _ in range(30):
        q = rng.uniform(hand.lower, hand.upper)
        data.qpos[sim.qpos_adr] = q
        mujoco.mj_kinematics(sim.model, data)
        geometry = hand.tip_geometry(q)
        for f in hand.fingers:
            c, d, n = geometry[f.name]
            assert np.linalg.norm(data.site_xpos[sim.contact_sites[f.name]] - c) <= 1e-12
            # The pad: a capsule of the tip radius whose surface passes through c with normal n.
            g = sim.pad_geoms[f.name]
            axis = data.geom_xmat[g].reshape(3, 3)[:, 2]
            assert abs(abs(float(axis @ d)) - 1.0) <= 1e-12
            assert np.linalg.norm(data.geom_xpos[g] - (c - f.tip_radius * n)) <= 1e-12
            assert sim.model.geom_size[g][0] == f.tip_radius == 0.012


def test_the_model_is_the_urdfs_with_servos_and_no_joint_friction(allegro) -> None:  # noqa: ANN001
    hand, sim = allegro
    m = sim.model
    assert m.nu == hand.nq and np.all(m.dof_frictionloss[sim.dof_adr] == 0) and np.all(m.dof_damping[sim.dof_adr] == 0)
    assert np.allclose(m.jnt_range[[m.joint(n).id for n in hand.joint_names]], np.c_[hand.lower, hand.upper])
    assert np.all(m.actuator_forcerange[sim.actuators] == [-15.0, 15.0])  # the URDF's effort
    # Only the pad-object pairs collide: every geom has contype = conaffinity = 0.
    assert not m.geom_contype.any() and not m.geom_conaffinity.any() and m.npair == len(hand.fingers)
    assert set(m.pair_dim) == {6}
    # The servos hold a configuration against gravity (nothing touches the sphere, far away).
    q = hand.neutral()
    run = Simulation(sim, q)
    run.hold(0.5)
    assert np.abs(run.q - q).max() < 2e-3


def test_condim_reaches_the_pairs() -> None:
    hand = load_hand("allegro-right")
    sim = build_hand_model(hand, Sphere(diameter=0.06), "dragon-skin-30", SimSettings(condim=3))
    assert set(sim.model.pair_dim) == {3} and {c.condim for c in sim.contacts.values()} == {3}
    with pytest.raises(InvalidInput, match="condim: expected one of 3, 4, 6"):
        SimSettings(condim=5)


def test_squeeze_pushes_each_contact_along_its_pad_normal() -> None:
    hand = load_hand("allegro-right")
    q = hand.neutral()
    depths = {"thumb": 0.002, "index": 0.0015}
    out = squeezed_contacts(hand, q, depths)
    before, after = hand.contact_points(q), hand.contact_points(out)
    for f, depth in depths.items():
        assert np.linalg.norm(after[f] - (before[f] + depth * hand.pad_normal(f, q))) <= 1e-9
    assert np.array_equal(out[list(hand.finger("middle").q_indices)], q[list(hand.finger("middle").q_indices)])


def test_hands_it_cannot_build_are_refused() -> None:
    with pytest.raises(InvalidInput, match="from its URDF file"):
        build_hand_model(load_hand(HandParameters(name="ring3", n_fingers=3)), Sphere(), "ecoflex-00-30")
    with pytest.raises(InvalidInput, match="locked joints"):
        build_hand_model(load_hand("allegro-right", lock=["joint_0.0"]), Sphere(), "ecoflex-00-30")
    with pytest.raises(InvalidInput, match="capsule pad only"):
        build_hand_model(load_hand("allegro-right"), Sphere(), "ecoflex-00-30", SimSettings(pad="slide"))
