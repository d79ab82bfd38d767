"""graspopt.model.chain and graspopt.model.kinematics against Pinocchio and finite differences.

The compiled walk (:mod:`graspopt.model.kinematics`) against Pinocchio on the chains of the
test models below and on every kind of hand graspopt loads (built-in, vendored third-party
with mimic joints, generated: mimic, locked, three joints, thumb, rounded frames, mirrored
axes, a tip offset), at 1e-12 m and for rotations and Jacobians. Timing: studies/bench_equilibrium.py.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from graspopt.errors import FrameNotFound, HandModelError, InvalidInput
from graspopt.model.chain import FixedStep, FrameChain, JointStep, frame_chain
from graspopt.model.kinematics import FramePoses, forward, frame_jacobian

from helpers import PROTOTYPE_URDF, allegro_urdf, random_configurations

N_SAMPLES = 1000
TOL = 1e-12


# Exercises what the hands do not: a general (Rodrigues) revolute axis, rpy origins, a frame
# behind a fixed joint, aligned / negative / unaligned prismatic axes, and a second branch
# with a continuous joint (nq = 2, nv = 1), named to come first in q, so that idx_q != idx_v
# on the other branch. Limits in rad or m.
_LIM = '<limit lower="-2.5" upper="2.5" effort="1" velocity="1"/>'
MIXED_URDF = f"""<robot name="mixed">
  <link name="base"/><link name="c1"/><link name="l1"/><link name="l2"/><link name="l3"/>
  <link name="l4"/><link name="l5"/><link name="tool"/>
  <joint name="a_spin" type="continuous"><parent link="base"/><child link="c1"/>
    <origin xyz="0 0.2 0" rpy="0 0 0.4"/><axis xyz="0 0 1"/></joint>
  <joint name="rev_general" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0.1 -0.02 0.03" rpy="0.3 -0.7 1.1"/><axis xyz="0.3 -0.5 0.8"/>{_LIM}</joint>
  <joint name="pris_y" type="prismatic"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.05" rpy="-0.2 0.1 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.05" upper="0.05" effort="1" velocity="1"/></joint>
  <joint name="rev_negz" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.04 0 0" rpy="0 0.5 0"/><axis xyz="0 0 -1"/>{_LIM}</joint>
  <joint name="pris_general" type="prismatic"><parent link="l3"/><child link="l4"/>
    <origin xyz="0 0.03 0" rpy="0 0 0"/><axis xyz="-0.6 0 0.8"/>
    <limit lower="-0.05" upper="0.05" effort="1" velocity="1"/></joint>
  <joint name="rev_x" type="revolute"><parent link="l4"/><child link="l5"/>
    <origin xyz="0 0 0.02" rpy="1.0 0 -0.3"/><axis xyz="1 0 0"/>{_LIM}</joint>
  <joint name="tool_fixed" type="fixed"><parent link="l5"/><child link="tool"/>
    <origin xyz="0.01 0.02 0.03" rpy="0.2 0.3 -0.4"/></joint>
</robot>"""


def load_models() -> dict[str, pin.Model]:
    return {
        "prototype": pin.buildModelFromUrdf(str(PROTOTYPE_URDF)),
        "allegro_right": pin.buildModelFromUrdf(str(allegro_urdf())),
        "mixed": pin.buildModelFromXML(MIXED_URDF),
    }


MODELS = load_models()


#: Frames whose chain crosses an unsupported joint (only the mixed model's continuous branch).
UNSUPPORTED_FRAMES = {"mixed": {"a_spin", "c1"}}


def chain_frames(model_name: str) -> list[int]:
    """Ids of the frames whose chains hold only supported joints."""
    model = MODELS[model_name]
    skip = UNSUPPORTED_FRAMES.get(model_name, set())
    return [f for f in range(model.nframes) if model.frames[f].name not in skip]


def pinocchio_reference(model: pin.Model, qs: np.ndarray):
    """Frame rotations (F, N, 3, 3), positions (F, N, 3) and world-aligned translational
    Jacobians (F, N, 3, nv) of every frame, from Pinocchio."""
    data = model.createData()
    nf, n = model.nframes, qs.shape[0]
    rot, pos, jac = np.empty((nf, n, 3, 3)), np.empty((nf, n, 3)), np.empty((nf, n, 3, model.nv))
    for k, q in enumerate(qs):
        pin.computeJointJacobians(model, data, q)
        pin.framesForwardKinematics(model, data, q)
        for f in range(nf):
            rot[f, k] = data.oMf[f].rotation
            pos[f, k] = data.oMf[f].translation
            jac[f, k] = pin.getFrameJacobian(model, data, f, pin.LOCAL_WORLD_ALIGNED)[:3]
    return rot, pos, jac


@pytest.fixture(scope="module", params=sorted(MODELS))
def case(request):
    model = MODELS[request.param]
    qs = random_configurations(model, N_SAMPLES, seed=20240604)
    return request.param, model, qs, pinocchio_reference(model, qs)


# --- forward kinematics and Jacobians against Pinocchio -----------------------------------


def test_forward_matches_pinocchio_for_every_frame(case):
    name, model, qs, (rot_ref, pos_ref, _) = case
    for f in chain_frames(name):
        rot, pos = forward(frame_chain(model, f), qs)
        assert rot.shape == (N_SAMPLES, 3, 3) and pos.shape == (N_SAMPLES, 3)
        np.testing.assert_allclose(pos, pos_ref[f], rtol=0, atol=TOL, err_msg=model.frames[f].name)
        np.testing.assert_allclose(rot, rot_ref[f], rtol=0, atol=TOL, err_msg=model.frames[f].name)


def test_jacobian_matches_pinocchio_for_every_frame(case):
    name, model, qs, (_, _, jac_ref) = case
    for f in chain_frames(name):
        jac = frame_jacobian(frame_chain(model, f), qs)
        assert jac.shape == (N_SAMPLES, 3, model.nv)
        np.testing.assert_allclose(jac, jac_ref[f], rtol=0, atol=TOL, err_msg=model.frames[f].name)


def test_jacobian_matches_central_differences(case):
    """d p / d v by central differences of forward(); q moves along each 1-dof joint."""
    name, model, qs, _ = case
    h = 1e-6  # [rad or m]; truncation ~h² |p'''| ~ 1e-13, rounding ~1e-16 / h ~ 1e-10
    for f in chain_frames(name):
        chain = frame_chain(model, f)
        jac = frame_jacobian(chain, qs)
        fd = np.zeros_like(jac)
        for step in chain.joints:
            dq = np.zeros(model.nq)
            dq[step.idx_q] = h
            plus, minus = forward(chain, qs + dq).position, forward(chain, qs - dq).position
            fd[:, :, step.idx_v] = (plus - minus) / (2 * h)
        np.testing.assert_allclose(jac, fd, rtol=0, atol=1e-7, err_msg=f"{name}: {chain.frame_name}")


def test_any_memory_layout_of_q_gives_the_same_rows():
    """The compiled walk reads q in any layout: Fortran order, a strided view, a read-only array."""
    model = MODELS["allegro_right"]
    qs = random_configurations(model, 50, seed=20240604)
    chain = frame_chain(model, "link_15.0_tip")
    ref = forward(chain, qs)
    wide = np.zeros((100, 2 * model.nq))
    wide[::2, ::2] = qs
    frozen = qs.copy()
    frozen.setflags(write=False)
    for q in (np.asfortranarray(qs), wide[::2, ::2], frozen):
        got = forward(chain, q)
        np.testing.assert_array_equal(got.rotation, ref.rotation)
        np.testing.assert_array_equal(got.position, ref.position)
        np.testing.assert_array_equal(frame_jacobian(chain, q), frame_jacobian(chain, qs))


def _hands():
    """Every kind of hand graspopt loads: built in, vendored third-party (mimic joints, named tips),
    generated (mimic, locked wrist, three joints, a thumb, rounded frames, mirrored axes, a tip offset)."""
    from graspopt.model.generator import PROTOTYPE, HandParameters, hand_urdf
    from graspopt.model.hand import load_hand

    data = Path(__file__).resolve().parents[1] / "data"
    tips = {f"f{k}": f"finger_tip_link_{k}" for k in (0, 120, 240)}
    return {
        "prototype": load_hand("prototype"),
        "allegro-right": load_hand("allegro-right"),
        "allegro-left": load_hand("allegro-left"),
        "dexmate-f5d6": load_hand(data / "dexmate_f5d6" / "f5d6_right.urdf"),
        "trifinger-pro": load_hand(data / "trifinger_pro" / "trifingerpro.urdf", tips=tips),
        "mimic-distal": load_hand(HandParameters(mimic_distal=-0.8)),
        "wrist-locked": load_hand(hand_urdf(HandParameters(wrist=True)), lock={"wrist": 0.3}),
        "three-joints-thumb": load_hand(HandParameters(n_fingers=4, thumb=True, finger_joints=3)),
        "rounded-mirrored": load_hand(HandParameters(angle_decimals=4, mirrored=True, n_fingers=3)),
        "tip-offset": load_hand(
            HandParameters(tip_on_joint=True), tips={f: (f"{f}_link4", (0.0, 0.0, PROTOTYPE.l4)) for f in "AB"}
        ),
    }


@pytest.fixture(scope="module")
def hands():
    return _hands()


def test_forward_and_jacobian_match_pinocchio_on_every_kind_of_hand(hands):
    """Each finger's contact frame and joint frames, 100 seeded q inside the limits (and 10 % beyond), 1e-12."""
    for name, hand in hands.items():
        model = hand.model
        rng = np.random.default_rng(11)
        span = hand.upper - hand.lower
        qs = rng.uniform(hand.lower - 0.1 * span, hand.upper + 0.1 * span, (100, hand.nq))
        qs[0] = hand.lower  # every joint at its limit
        qs[1] = hand.upper
        joints = {j for f in hand.fingers for j in (*f.joint_ids, f.distal_joint)}
        frames = sorted(
            {f.contact_frame_id for f in hand.fingers}
            | {i for i, fr in enumerate(model.frames) if fr.parentJoint in joints}
        )
        data = model.createData()
        rot_ref, pos_ref, jac_ref = (
            np.empty((len(frames), 100, 3, 3)),
            np.empty((len(frames), 100, 3)),
            np.empty((len(frames), 10, 3, model.nv)),
        )
        for k, q in enumerate(qs):
            pin.framesForwardKinematics(model, data, q)
            for i, fid in enumerate(frames):
                rot_ref[i, k], pos_ref[i, k] = data.oMf[fid].rotation, data.oMf[fid].translation
                if k < 10:
                    jac_ref[i, k] = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
        for i, fid in enumerate(frames):
            chain = frame_chain(model, fid)
            rot, pos = forward(chain, qs)
            where = f"{name}: {model.frames[fid].name}"
            np.testing.assert_allclose(pos, pos_ref[i], rtol=0, atol=TOL, err_msg=where)
            np.testing.assert_allclose(rot, rot_ref[i], rtol=0, atol=TOL, err_msg=where)
            np.testing.assert_allclose(frame_jacobian(chain, qs[:10]), jac_ref[i], rtol=0, atol=TOL, err_msg=where)


def test_single_configuration_equals_its_row_of_the_batch():
    model = MODELS["allegro_right"]
    qs = random_configurations(model, 5, seed=3)
    chain = frame_chain(model, "link_15.0_tip")
    batch = forward(chain, qs)
    one = forward(chain, qs[2])
    assert isinstance(one, FramePoses)
    assert one.rotation.shape == (3, 3) and one.position.shape == (3,)
    np.testing.assert_array_equal(one.rotation, batch.rotation[2])
    np.testing.assert_array_equal(one.position, batch.position[2])
    assert frame_jacobian(chain, qs[2]).shape == (3, model.nv)
    np.testing.assert_array_equal(frame_jacobian(chain, qs[2]), frame_jacobian(chain, qs)[2])
    # an empty batch is a batch
    empty = forward(chain, np.empty((0, model.nq)))
    assert empty.rotation.shape == (0, 3, 3) and empty.position.shape == (0, 3)


def test_forward_does_not_modify_or_alias_its_input():
    model = MODELS["prototype"]
    qs = random_configurations(model, 4, seed=5)
    before = qs.copy()
    chain = frame_chain(model, "A_contact")
    rot, pos = forward(chain, qs)
    np.testing.assert_array_equal(qs, before)
    rot[:] = 0.0  # results are the caller's own arrays
    np.testing.assert_allclose(forward(chain, qs).rotation[:, 2, 2] ** 2 <= 1.0, True)


# --- the chain itself ----------------------------------------------------------------------


def test_prototype_contact_chain_structure():
    model = MODELS["prototype"]
    chain = frame_chain(model, "A_contact")
    assert isinstance(chain, FrameChain)
    assert chain.frame_name == "A_contact" and chain.frame_id == model.getFrameId("A_contact")
    assert chain.q_indices == (0, 1, 2, 3) and chain.v_indices == (0, 1, 2, 3)
    assert [s.name for s in chain.joints] == ["A_joint1", "A_joint2", "A_joint3", "A_joint4"]
    assert [s.joint_type for s in chain.joints] == ["JointModelRZ"] + ["JointModelRY"] * 3
    assert [s.axis_index for s in chain.joints] == [2, 1, 1, 1]
    # fixed, joint, fixed, joint, ..., fixed: no two fixed steps in a row
    kinds = [type(s) for s in chain.steps]
    assert kinds == [FixedStep, JointStep] * 4 + [FixedStep]
    np.testing.assert_allclose(chain.steps[-1].translation, [0.0, 0.0, 0.030])  # L4 [m]
    assert chain.nq == model.nq == 8 and chain.nv == 8
    chain_b = frame_chain(model, model.getFrameId("B_contact"))
    assert chain_b.q_indices == (4, 5, 6, 7)


def test_consecutive_fixed_steps_are_collapsed():
    """The mixed tool frame sits behind a fixed URDF joint: one fixed step after rev_x."""
    model = MODELS["mixed"]
    chain = frame_chain(model, "tool")
    for a, b in zip(chain.steps[:-1], chain.steps[1:], strict=True):
        assert not (isinstance(a, FixedStep) and isinstance(b, FixedStep))
    assert isinstance(chain.steps[-1], FixedStep) and isinstance(chain.steps[-2], JointStep)
    assert chain.steps[-2].name == "rev_x"
    # the universe frame has no steps at all (identity placements are dropped)
    assert frame_chain(model, 0).steps == ()


def test_thumb_has_the_unaligned_axis_of_the_urdf():
    model = MODELS["allegro_right"]
    chain = frame_chain(model, "link_15.0_tip")
    first = chain.joints[0]
    assert first.name == "joint_12.0" and first.joint_type == "JointModelRevoluteUnaligned"
    assert first.kind == "revolute" and first.axis_index is None
    np.testing.assert_array_equal(first.axis, [-1.0, 0.0, 0.0])  # URDF: <axis xyz="-1 0 0"/>
    assert [s.name for s in chain.joints] == [f"joint_{i}.0" for i in (12, 13, 14, 15)]
    assert chain.q_indices == (4, 5, 6, 7)
    tips = ["link_3.0_tip", "link_7.0_tip", "link_11.0_tip", "link_15.0_tip"]
    assert sorted(q for t in tips for q in frame_chain(model, t).q_indices) == list(range(16))


@pytest.mark.parametrize("model_name", sorted(MODELS))
def test_axes_agree_with_pinocchio_motion_subspace(model_name):
    """The axis read from the joint type / extract().axis is the joint's motion subspace S."""
    model = MODELS[model_name]
    seen = 0
    for f in chain_frames(model_name):
        for step in frame_chain(model, f).joints:
            jm = model.joints[step.joint_id]
            jd = jm.createData()
            jm.calc(jd, pin.neutral(model))
            s = np.asarray(jd.S).reshape(6)
            lin, ang = s[:3], s[3:]
            if step.kind == "revolute":
                expect_ang, expect_lin = step.axis, np.zeros(3)
            else:
                expect_ang, expect_lin = np.zeros(3), step.axis
            np.testing.assert_allclose(ang, expect_ang, rtol=0, atol=1e-15)
            np.testing.assert_allclose(lin, expect_lin, rtol=0, atol=1e-15)
            assert step.idx_q == jm.idx_q and step.idx_v == jm.idx_v
            seen += 1
    assert seen > 0


def test_mixed_chain_indices_skip_the_continuous_joint():
    model = MODELS["mixed"]
    for name in UNSUPPORTED_FRAMES["mixed"]:
        with pytest.raises(HandModelError, match="joint 'a_spin' on the chain .* JointModelRUBZ"):
            frame_chain(model, name)
    chain = frame_chain(model, "tool")
    names = ["rev_general", "pris_y", "rev_negz", "pris_general", "rev_x"]
    assert [s.name for s in chain.joints] == names
    assert [s.kind for s in chain.joints] == ["revolute", "prismatic"] * 2 + ["revolute"]
    assert chain.q_indices == (2, 3, 4, 5, 6)  # 'spin' holds q[0:2] = (cos, sin)
    assert chain.v_indices == (1, 2, 3, 4, 5)  # and v[0]
    general = np.array([0.3, -0.5, 0.8])  # the URDF's axis, normalised by Pinocchio
    np.testing.assert_allclose(chain.joints[0].axis, general / np.linalg.norm(general))
    np.testing.assert_allclose(np.linalg.norm(chain.joints[0].axis), 1.0, rtol=0, atol=1e-15)


def test_chain_is_frozen_and_its_arrays_read_only():
    chain = frame_chain(MODELS["prototype"], "A_contact")
    with pytest.raises(dataclasses.FrozenInstanceError):
        chain.nq = 3  # type: ignore[misc]
    with pytest.raises(ValueError, match="read-only"):
        chain.steps[0].translation[0] = 1.0
    with pytest.raises(ValueError, match="read-only"):
        chain.joints[0].axis[0] = 1.0


# --- unsupported joints and bad input ------------------------------------------------------


def _one_joint_urdf(jtype: str, axis: str = "1 0 0", extra: str = "") -> str:
    limit = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'
    return f"""<robot name="bad"><link name="base"/><link name="l1"/><link name="l2"/>
  <joint name="bad_joint" type="{jtype}"><parent link="base"/><child link="l1"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/><axis xyz="{axis}"/>{limit}</joint>
  <joint name="ok_joint" type="revolute"><parent link="l1"/><child link="l2"/>
    <axis xyz="0 1 0"/>{limit}{extra}</joint>
</robot>"""


@pytest.mark.parametrize(
    ("jtype", "axis", "match"),
    [
        ("floating", "1 0 0", r"joint 'bad_joint' .* type JointModelFreeFlyer: a floating joint"),
        ("planar", "0 0 1", r"joint 'bad_joint' .* type JointModelPlanar: a planar joint"),
        ("continuous", "1 0 0", r"joint 'bad_joint' .* type JointModelRUBX: a continuous joint"),
        (
            "continuous",
            "0.6 0.8 0",
            r"joint 'bad_joint' .* type JointModelRevoluteUnboundedUnaligned: a continuous joint",
        ),
        ("revolute", "0 0 0", r"'bad_joint' \(JointModelRevoluteUnaligned\) .* has no direction"),
    ],
)
def test_unsupported_joint_raises_naming_joint_and_type(jtype, axis, match):
    model = pin.buildModelFromXML(_one_joint_urdf(jtype, axis))
    with pytest.raises(HandModelError, match=match):
        frame_chain(model, "l2")
    # the base frame's chain does not cross the joint, so it is fine
    assert frame_chain(model, "base").steps == ()


@pytest.mark.parametrize(
    ("jtype", "axis", "multiplier", "offset"),
    [("revolute", "1 0 0", 2.0, 0.0), ("revolute", "0.6 0 0.8", -0.7, 0.25), ("prismatic", "0 0 1", 1.5, -0.01)],
)
def test_mimic_joint_follows_its_leader_as_pinocchio_does(jtype, axis, multiplier, offset):
    """A mimic joint reads its leader's coordinate: FK and Jacobian agree with Pinocchio's mimic model."""
    xml = _one_joint_urdf(jtype, axis, extra=f'<mimic joint="bad_joint" multiplier="{multiplier}" offset="{offset}"/>')
    xml = xml.replace('<joint name="ok_joint" type="revolute">', f'<joint name="ok_joint" type="{jtype}">')
    xml = xml.replace('<axis xyz="0 1 0"/>', f'<axis xyz="{axis}"/>')
    model = pin.buildModelFromXML(xml, mimic=True)
    assert model.nq == 1
    chain = frame_chain(model, "l2")
    mimic = chain.joints[-1]
    assert (mimic.joint_type, mimic.scaling, mimic.offset) == ("JointModelMimic", multiplier, offset)
    assert chain.q_indices == (0,) and chain.v_indices == (0,)
    qs = np.random.default_rng(3).uniform(-1, 1, size=(20, 1))
    rot, pos = forward(chain, qs)
    jac = frame_jacobian(chain, qs)
    data = model.createData()
    fid = model.getFrameId("l2")
    for i, q in enumerate(qs):
        pin.framesForwardKinematics(model, data, q)
        assert np.allclose(rot[i], data.oMf[fid].rotation, atol=1e-14)
        assert np.allclose(pos[i], data.oMf[fid].translation, atol=1e-14)
        expected = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
        assert np.allclose(jac[i], np.reshape(expected, (3, -1)), atol=1e-13)


def test_root_free_flyer_raises():
    model = pin.buildModelFromXML(_one_joint_urdf("revolute"), pin.JointModelFreeFlyer())
    match = r"type JointModelFreeFlyer: a floating joint .* fix the base"
    with pytest.raises(HandModelError, match=match):
        frame_chain(model, "l1")


def test_unknown_frame_and_bad_ids():
    model = MODELS["prototype"]
    with pytest.raises(FrameNotFound, match=r"frame 'C_contact' not found; available: .*A_contact"):
        frame_chain(model, "C_contact")
    with pytest.raises(InvalidInput, match=r"frame id 99 is out of range: the model has 22 frames"):
        frame_chain(model, 99)
    with pytest.raises(InvalidInput, match="out of range"):
        frame_chain(model, -1)
    with pytest.raises(InvalidInput, match="frame must be a frame name"):
        frame_chain(model, 2.0)  # type: ignore[arg-type]
    with pytest.raises(InvalidInput, match="frame must be a frame name"):
        frame_chain(model, True)


@pytest.mark.parametrize("fn", [forward, frame_jacobian])
def test_bad_configurations_raise(fn):
    chain = frame_chain(MODELS["prototype"], "A_contact")
    with pytest.raises(InvalidInput, match=r"expected shape \(8,\) or \(N, 8\), got \(4,\)"):
        fn(chain, np.zeros(4))
    with pytest.raises(InvalidInput, match=r"got \(2, 3, 8\)"):
        fn(chain, np.zeros((2, 3, 8)))
    q = np.zeros((3, 8))
    q[1, 5] = np.nan
    with pytest.raises(InvalidInput, match=r"non-finite value at index \(1, 5\)"):
        fn(chain, q)
    with pytest.raises(InvalidInput, match=r"non-finite value at index \(2,\): inf"):
        fn(chain, [0, 0, np.inf, 0, 0, 0, 0, 0])


# --- timing (not a test) -------------------------------------------------------------------


def _timing_report(n_batch: int = 100_000, n_loop: int = 20_000) -> None:
    import time

    model = MODELS["prototype"]
    data = model.createData()
    chain = frame_chain(model, "A_contact")
    fid = chain.frame_id
    qs = random_configurations(model, n_batch, seed=1)

    def best(fn, repeats):
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            fn()
            times.append(time.perf_counter() - t0)
        return min(times), float(np.median(times))

    fk_best, fk_med = best(lambda: forward(chain, qs), 7)
    jac_best, jac_med = best(lambda: frame_jacobian(chain, qs), 7)

    def loop():
        for q in qs[:n_loop]:
            pin.framesForwardKinematics(model, data, q)
            data.oMf[fid].translation  # noqa: B018 - read the result as a caller would

    loop_best, loop_med = best(loop, 3)
    us = 1e6
    print(f"prototype A_contact, N = {n_batch}:")
    timings = [("forward", fk_best, fk_med), ("frame_jacobian", jac_best, jac_med)]
    for label, t_best, t_med in timings:
        print(f"  compiled {label:<12}{t_best / n_batch * us:.3f} us/config (median {t_med / n_batch * us:.3f})")
    print(
        f"  Python loop over pin.framesForwardKinematics ({n_loop} configs) "
        f"{loop_best / n_loop * us:.3f} us/config (median {loop_med / n_loop * us:.3f})"
    )
    print(f"  speed-up of forward over the loop: {loop_best / n_loop / (fk_best / n_batch):.1f}x")


if __name__ == "__main__":
    _timing_report()
