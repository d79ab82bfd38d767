"""Tests of graspopt.sim: the material mapping, the MuJoCo hand, executed plans, drops.

The mapping tests need only numpy; the rest need MuJoCo (the extra ``sim``) and are skipped
without it.
"""

from __future__ import annotations

import dataclasses
import math
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspopt.contact.materials import Material, get_material
from graspopt.errors import InvalidInput, MissingDependency
from graspopt.sim.contact import contact_parameters

from helpers import MATERIALS as BUILTIN

SETTINGS = settings(derandomize=True, max_examples=40, deadline=None)
# Independent inputs of the Hertz model (materials.py's defaults, written from their sources).
TIP_R = 0.010  # m: the prototype's pad radius
GRIP_F = 1240.0 * math.pi / 6.0 * 0.070**3 * 9.80665  # N: weight of a solid PLA 70 mm sphere


def hertz(material: str) -> tuple[float, float]:
    """(a, K) of the built-in material at the default R and F, computed here from E."""
    e_star = get_material(material).youngs_modulus / (1.0 - 0.5**2)
    a = (3.0 * GRIP_F * TIP_R / (4.0 * e_star)) ** (1.0 / 3.0)
    return a, GRIP_F * TIP_R / a**2  # K = F / δ0, δ0 = a² / R


# ------------------------------------------------------------------ the mapping (no MuJoCo)
@SETTINGS
@given(
    st.sampled_from(BUILTIN),
    st.floats(1.0, 50.0),
    st.floats(0.5, 0.999),
    st.floats(0.5, 2.0),
    st.integers(1, 4),
)
def test_time_constant_gives_the_hertz_secant_stiffness(material, a_hat, d, zeta, points):
    c = contact_parameters(material, a_hat, impedance=d, damping_ratio=zeta, points=points, timestep=1e-4)
    a, k = hertz(material)
    tau, z = c.solref
    # MuJoCo's static soft-constraint force per point: f = r / (τ² ζ² (1 − d) Â); summed.
    assert points / (tau**2 * z**2 * (1.0 - d) * a_hat) == pytest.approx(k, rel=1e-9)
    assert c.stiffness == pytest.approx(k, rel=1e-9)
    assert c.hertz_radius == pytest.approx(a, rel=1e-9)
    assert c.solimp[0] == c.solimp[1] == d  # constant impedance: a linear spring


@pytest.mark.parametrize("material", BUILTIN)
def test_friction_of_a_soft_finger(material):
    c = contact_parameters(material, 10.0)
    mu = get_material(material).friction_coefficient
    a, _ = hertz(material)
    assert c.condim == 6
    assert c.friction[:2] == (mu, mu)
    assert c.friction[2] == pytest.approx(3.0 * math.pi / 16.0 * mu * a, rel=1e-12)  # Hertz torsion
    assert c.friction[3] == c.friction[4] == pytest.approx(a / 3.0, rel=1e-12)  # flat-punch tilt


def test_softer_is_softer_and_wider():
    cs = [contact_parameters(m, 10.0) for m in BUILTIN]
    assert cs[0].stiffness > cs[1].stiffness > cs[2].stiffness
    assert cs[0].hertz_radius < cs[1].hertz_radius < cs[2].hertz_radius


def test_mapping_refuses_bad_input():
    with pytest.raises(InvalidInput, match="inverse_mass"):
        contact_parameters("ecoflex-00-30", 0.0)
    with pytest.raises(InvalidInput, match="impedance"):
        contact_parameters("ecoflex-00-30", 10.0, impedance=1.0)
    with pytest.raises(InvalidInput, match="points"):
        contact_parameters("ecoflex-00-30", 10.0, points=0)
    with pytest.raises(InvalidInput, match=r"expected timestep <= "):
        contact_parameters("dragon-skin-30", 10.0, timestep=0.1)
    fixed = Material(name="fixed-r", friction_coefficient=0.5, clearance_radius=0.002)
    with pytest.raises(InvalidInput, match="Hertz contact"):
        contact_parameters(fixed, 10.0)


def test_missing_mujoco_says_how_to_install(monkeypatch):
    from graspopt.sim._mujoco import require_mujoco

    monkeypatch.setitem(sys.modules, "mujoco", None)  # import mujoco -> ImportError
    with pytest.raises(MissingDependency, match=r"pip install 'graspopt\[sim\]'"):
        require_mujoco()


# ------------------------------------------------------------------------------- MuJoCo
@pytest.fixture(scope="module")
def mujoco():
    return pytest.importorskip("mujoco")


@pytest.fixture(scope="module")
def hand():
    from graspopt.model.hand import load_hand

    return load_hand()


@pytest.fixture(scope="module")
def grasp(hand):
    from graspopt.model.objects import Sphere
    from graspopt.planning.start import initial_grasp

    return initial_grasp(hand, Sphere())


def test_mujoco_hand_is_the_urdf_hand(mujoco, hand, grasp):
    from graspopt.sim.model import build_model

    sim = build_model(grasp.obj, "ecoflex-00-30")
    assert sim.joint_names == tuple(hand.joint_names)
    m = sim.model
    np.testing.assert_allclose(
        m.jnt_range[[m.joint(j).id for j in sim.joint_names]], np.c_[hand.lower, hand.upper], atol=1e-12
    )
    data = sim.data()
    rng = np.random.default_rng(6)
    for _ in range(5):
        q = rng.uniform(hand.lower, hand.upper)
        data.qpos[sim.qpos_adr] = q
        mujoco.mj_kinematics(m, data)
        fk = hand.contact_points(q)  # Pinocchio, from the same URDF
        for f in sim.fingers:
            np.testing.assert_allclose(data.site_xpos[sim.contact_sites[f]], fk[f], atol=1e-9)


@pytest.mark.parametrize("material", ["dragon-skin-30", "ecoflex-00-30"])
def test_static_press_has_the_mapped_stiffness(mujoco, hand, grasp, material):
    from graspopt.sim.model import build_model
    from graspopt.sim.run import Simulation, squeeze_depths, squeezed

    sim = build_model(grasp.obj, material)
    run = Simulation(sim, grasp.q)
    run.grasp(squeezed(hand, grasp.q, squeeze_depths(sim, hand, grasp.q, grasp.fingers)), gravity=False)
    pads = run.pad_contacts()
    _, k = hertz(material)
    for f in grasp.fingers:
        force, depth = pads[f]  # measured by MuJoCo's solver
        assert force / depth == pytest.approx(k, rel=2e-3)
        assert force == pytest.approx(GRIP_F, rel=1e-2)  # the squeeze gives the design grip


def test_task_moves_the_object_as_commanded(mujoco, hand):
    from graspopt.sim.run import simulate_task

    r = simulate_task("b", "sphere", "ecoflex-00-30", hand=hand)  # +15 mm along z
    assert not r.dropped and r.drop_time is None
    assert all(r.contacts_end.values())
    assert 95.0 <= r.translation_percent <= 105.0
    assert r.rotation_percent is None
    off_axis = r.achieved_translation - (r.achieved_translation @ [0, 0, 1]) * np.array([0, 0, 1])
    assert np.linalg.norm(off_axis) < 5e-4
    assert np.linalg.norm(r.achieved_rotation) < math.radians(0.5)
    js = r.to_json()
    assert set(js) >= {"task", "object", "material", "commanded", "achieved", "achieved_percent", "dropped"}
    assert js["achieved_percent"]["translation"] == r.translation_percent


def test_rotation_task_turns_the_cube(mujoco, hand):
    from graspopt.sim.run import simulate_task

    r = simulate_task("c", "cube", "ecoflex-00-30", hand=hand)  # 15° about y
    assert not r.dropped
    assert 95.0 <= r.rotation_percent <= 105.0
    assert r.achieved_rotation[1] > 0.0  # the commanded sense: +y


def test_an_impossible_motion_drops_the_object_and_says_so(mujoco, hand, grasp):
    from graspopt.model.objects import Displacement
    from graspopt.planning.planner import plan
    from graspopt.sim.run import simulate_plan

    p = plan(hand, grasp, Displacement(translation=(0.0, 0.0, 0.005)), "ecoflex-00-30")
    opened = grasp.q.copy()
    for f in grasp.fingers:  # swing both proximal links 15° outwards: the pads leave the sphere
        opened[hand.finger(f).q_indices[1]] -= math.radians(15.0)
    r = simulate_plan(p, hand, waypoints=[grasp.q, opened])
    assert r.dropped and r.drop_time is not None
    assert not any(r.contacts_end.values())
    assert r.to_json()["dropped"] is True
    assert r.achieved_translation[2] < -0.05  # it fell, and the measurement shows it


def test_theta1_softer_holds_longer(mujoco, hand):
    from graspopt.sim.experiments import theta1_drop

    hard = theta1_drop("dragon-skin-30", +1, hand=hand)
    soft = theta1_drop("ecoflex-00-30", +1, hand=hand)
    assert hard.dropped and soft.dropped
    assert 0.0 < hard.angle < soft.angle < math.radians(60.0)


def test_phi_loss_without_gravity_is_near_twice_the_friction_angle(mujoco, hand):
    from graspopt.sim.experiments import phi_drop

    t = phi_drop("ecoflex-00-30", gravity=False, hand=hand)
    assert t.dropped
    # model.md: the symmetric bend loses equilibrium at φ = 2λ; MuJoCo's cone, shared with
    # torsion and rolling, lets go a little earlier.
    assert t.phi_measured == pytest.approx(2.0 * get_material("ecoflex-00-30").friction_angle, abs=math.radians(6.0))


def test_rotation_vector_against_pinocchio(mujoco):
    import pinocchio as pin

    from graspopt.sim.run import _rotation_vector

    rng = np.random.default_rng(3)
    for _ in range(20):
        qa, qb = rng.normal(size=4), rng.normal(size=4)
        qa, qb = qa / np.linalg.norm(qa), qb / np.linalg.norm(qb)
        ra, rb = (pin.Quaternion(q[0], q[1], q[2], q[3]).toRotationMatrix() for q in (qa, qb))
        expected = pin.log3(rb @ ra.T)
        np.testing.assert_allclose(_rotation_vector(mujoco, qb, qa), expected, atol=1e-9)


def test_sim_refuses_bad_input(mujoco, hand, grasp):
    from graspopt.model.objects import GraspedObject
    from graspopt.sim.experiments import theta1_drop
    from graspopt.sim.model import SimSettings, build_model
    from graspopt.sim.run import Simulation, simulate_task

    @dataclasses.dataclass(frozen=True, kw_only=True)
    class Torus(GraspedObject):  # an object kind the simulation does not model
        half_width: float = 0.035
        label: str = "torus"

        def surface_distance(self, points: object) -> np.ndarray:
            return np.zeros(np.shape(points)[:-1])

    with pytest.raises(InvalidInput, match="Sphere or a Cube"):
        build_model(Torus(), "ecoflex-00-30")
    with pytest.raises(InvalidInput, match="kp"):
        SimSettings(kp=-1.0)
    sim = build_model(grasp.obj, "ecoflex-00-30")
    with pytest.raises(InvalidInput, match="q0"):
        Simulation(sim, np.zeros(3))
    with pytest.raises(InvalidInput, match="criterion"):
        Simulation(sim, grasp.q, criterion="tumble")
    with pytest.raises(InvalidInput, match="task"):
        simulate_task("e", "sphere", "ecoflex-00-30", hand=hand)
    with pytest.raises(InvalidInput, match="direction"):
        theta1_drop("ecoflex-00-30", 2, hand=hand)
