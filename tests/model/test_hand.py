"""graspopt.model.hand: loading, finger discovery, kinematics against Pinocchio, malformed URDFs.

Every kinematic quantity is checked against an independent path: contact points against
``pinocchio.framesForwardKinematics`` on a fresh ``Data``, the contact Jacobian against central
finite differences, the distal angle against the prototype's known geometry (links along +z at
zero angles, right-handed flexion axes) and the pad normal against the paper's start.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspopt.errors import (
    FrameNotFound,
    HandModelError,
    InvalidInput,
    UnsupportedFingerStructure,
)
from graspopt.model.generator import PROTOTYPE, HandParameters, hand_urdf
from graspopt.model.hand import Hand, load_hand
from graspopt.solvers.closed_form import closed_form

from helpers import allegro_urdf

REPO = Path(__file__).resolve().parents[2]
PROTOTYPE_FILE = REPO / "urdf" / "two_finger_hand.urdf"
SETTINGS = settings(derandomize=True, max_examples=40, deadline=None)

ALLEGRO_FINGERS = {  # finger -> (joints, tip frame), from the URDF of example-robot-data
    "index": (("joint_0.0", "joint_1.0", "joint_2.0", "joint_3.0"), "link_3.0_tip"),
    "thumb": (("joint_12.0", "joint_13.0", "joint_14.0", "joint_15.0"), "link_15.0_tip"),
    "middle": (("joint_4.0", "joint_5.0", "joint_6.0", "joint_7.0"), "link_7.0_tip"),
    "ring": (("joint_8.0", "joint_9.0", "joint_10.0", "joint_11.0"), "link_11.0_tip"),
}


def random_q(hand: Hand, rng: np.random.Generator, n: int | None = None) -> np.ndarray:
    size = hand.nq if n is None else (n, hand.nq)
    return rng.uniform(hand.lower, hand.upper, size=size)


def fresh_fk(hand: Hand, q: np.ndarray) -> pin.Data:
    data = hand.model.createData()
    pin.framesForwardKinematics(hand.model, data, q)
    return data


# ---------------------------------------------------------------------------- loading


def check_prototype_fingers(hand: Hand, names: str = "AB") -> None:
    assert [f.name for f in hand.fingers] == list(names)
    assert hand.nq == 4 * len(names)
    for k, f in enumerate(hand.fingers):
        assert f.joint_names == tuple(f"{f.name}_joint{i}" for i in range(1, 5))
        assert f.contact_frame == f"{f.name}_contact"
        assert hand.model.frames[f.contact_frame_id].name == f.contact_frame
        assert f.joint_ids == tuple(hand.model.getJointId(n) for n in f.joint_names)
        assert f.q_indices == tuple(range(4 * k, 4 * k + 4))
        assert [hand.joint_names[i] for i in f.q_indices] == list(f.joint_names)


def test_load_prototype_by_name(proto: Hand) -> None:
    check_prototype_fingers(proto)
    assert proto.urdf is not None and proto.urdf.samefile(PROTOTYPE_FILE)
    lo, hi = PROTOTYPE.limits[1]
    assert proto.lower[1] == pytest.approx(lo) and proto.upper[1] == pytest.approx(hi)
    assert np.allclose(proto.neutral(), 0.5 * (proto.lower + proto.upper))
    assert "two_finger_hand.urdf" in repr(proto)


@pytest.mark.parametrize("as_path", [False, True])
def test_load_prototype_from_a_path(as_path: bool) -> None:
    hand = load_hand(PROTOTYPE_FILE if as_path else str(PROTOTYPE_FILE))
    check_prototype_fingers(hand)
    assert hand.urdf == PROTOTYPE_FILE.resolve()


def test_load_prototype_from_a_string() -> None:
    hand = load_hand(PROTOTYPE_FILE.read_text())
    check_prototype_fingers(hand)
    assert hand.urdf is None


def test_load_generated_three_finger_hand() -> None:
    hand = load_hand(HandParameters(n_fingers=3))
    check_prototype_fingers(hand, "ABC")
    assert all(hand.is_paper_structured(f) for f in hand.fingers)


@pytest.mark.parametrize("side", ["right", "left"])
def test_load_allegro(side: str) -> None:
    hand = load_hand(f"allegro-{side}")
    assert hand.urdf == allegro_urdf(side).resolve()
    assert hand.nq == 16
    assert {f.name for f in hand.fingers} == set(ALLEGRO_FINGERS)
    ids = [f.contact_frame_id for f in hand.fingers]
    assert ids == sorted(ids)  # documented order: contact frames in the model
    for f in hand.fingers:
        joints, tip = ALLEGRO_FINGERS[f.name]
        assert f.joint_names == joints
        assert f.contact_frame == tip
        assert f.q_indices == tuple(hand.model.joints[hand.model.getJointId(j)].idx_q for j in joints)
        assert hand.is_paper_structured(f) == (f.name != "thumb")


def test_explicit_tips_name_the_fingers() -> None:
    hand = load_hand(PROTOTYPE_FILE, tips={"left": "A_contact", "right": "B_contact"})
    assert [f.name for f in hand.fingers] == ["left", "right"]
    assert hand.finger("left").joint_names[0] == "A_joint1"
    listed = load_hand(PROTOTYPE_FILE, tips=["B_contact"])
    assert [f.name for f in listed.fingers] == ["B_contact"]
    # With one tip named, finger B keeps every joint that supports it.
    assert listed.fingers[0].joint_names == tuple(f"B_joint{i}" for i in range(1, 5))


def test_generated_urdf_is_the_committed_file() -> None:
    """``urdf/two_finger_hand.urdf`` is exactly what ``graspopt.model.generator`` generates (issue 2 §2)."""
    assert PROTOTYPE_FILE.read_text() == hand_urdf(PROTOTYPE)


# ---------------------------------------------------------------------------- kinematics


@pytest.mark.parametrize("source", ["prototype", "allegro-right"])
def test_contact_points_match_pinocchio(source: str) -> None:
    hand = load_hand(source)
    rng = np.random.default_rng(1)
    qs = random_q(hand, rng, 25)
    batch = hand.contact_points(qs)
    for i, q in enumerate(qs):
        data = fresh_fk(hand, q)
        single = hand.contact_points(q)
        assert set(single) == {f.name for f in hand.fingers}
        for f in hand.fingers:
            expected = data.oMf[hand.model.getFrameId(f.contact_frame)].translation
            assert single[f.name].shape == (3,)
            assert np.array_equal(single[f.name], expected)
            assert np.array_equal(batch[f.name][i], expected)
    assert all(v.shape == (25, 3) for v in batch.values())


@pytest.mark.parametrize(
    ("source", "finger"), [("prototype", "B"), ("allegro-right", "index"), ("allegro-right", "thumb")]
)
def test_contact_jacobian_matches_finite_differences(source: str, finger: str) -> None:
    hand = load_hand(source)
    rng = np.random.default_rng(2)
    h = 1e-6
    for _ in range(10):
        q = random_q(hand, rng)
        J = hand.contact_jacobian(finger, q)
        assert J.shape == (3, hand.model.nv)
        fd = np.empty_like(J)
        for k in range(hand.nq):
            dq = np.zeros(hand.nq)
            dq[k] = h
            fd[:, k] = (hand.contact_points(q + dq)[finger] - hand.contact_points(q - dq)[finger]) / (2 * h)
        assert np.allclose(J, fd, rtol=0, atol=1e-9)
        others = [i for i in range(hand.nq) if i not in hand.finger(finger).q_indices]
        assert np.all(J[:, others] == 0.0)


def wrap(a: float) -> float:
    return math.remainder(a, 2 * math.pi)


@SETTINGS
@given(st.lists(st.floats(0.0, 1.0), min_size=8, max_size=8))
def test_distal_angle_on_the_prototype(fractions: list[float]) -> None:
    """Links stand along +z at zero angles and flex towards +x: ω = π/2 − θ2 − θ3 − θ4."""
    hand = load_hand("prototype")
    q = hand.lower + np.array(fractions) * (hand.upper - hand.lower)
    data = fresh_fk(hand, q)
    for f, facing in zip(hand.fingers, (1.0, -1.0), strict=True):
        t1, t2, t3, t4 = q[list(f.q_indices)]
        assert wrap(hand.distal_angle(f, q) - (math.pi / 2 - t2 - t3 - t4)) == pytest.approx(0.0, abs=1e-12)
        # Independently from the URDF: A faces +x, B faces −x, both yawed by θ1 about +z.
        e_x = facing * np.array([math.cos(t1), math.sin(t1), 0.0])
        e_y = facing * np.array([-math.sin(t1), math.cos(t1), 0.0])
        e_z = np.array([0.0, 0.0, 1.0])
        axes = hand.finger_axes(f, q)
        assert np.allclose(np.stack(axes), np.stack([e_x, e_y, e_z]), atol=1e-15)
        d = data.oMf[f.contact_frame_id].translation - data.oMi[f.joint_ids[3]].translation
        assert np.linalg.norm(d) == pytest.approx(PROTOTYPE.l4, abs=1e-15)
        omega = hand.distal_angle(f, q)
        assert np.allclose(d / PROTOTYPE.l4, math.cos(omega) * e_x + math.sin(omega) * e_z, atol=1e-12)


def test_distal_angle_on_allegro(allegro: Hand) -> None:
    """On the Allegro fingers, too, ω + θ2 + θ3 + θ4 is constant and ω = π/2 at zero joints."""
    rng = np.random.default_rng(3)
    for name in ("index", "middle", "ring"):
        f = allegro.finger(name)
        assert allegro.distal_angle(f, np.zeros(16)) == pytest.approx(math.pi / 2, abs=1e-12)
        for q in random_q(allegro, rng, 20):
            _, t2, t3, t4 = q[list(f.q_indices)]
            assert wrap(allegro.distal_angle(f, q) + t2 + t3 + t4 - math.pi / 2) == pytest.approx(0.0, abs=1e-12)
            e_x, e_y, e_z = allegro.finger_axes(f, q)
            data = fresh_fk(allegro, q)
            R2 = data.oMi[f.joint_ids[1]].rotation
            assert np.allclose(e_y, R2[:, 1], atol=1e-15)  # joint 2's axis, "0 1 0" in the URDF
            assert np.allclose(e_z, data.oMi[f.joint_ids[0]].rotation[:, 2], atol=1e-15)
            assert np.allclose(e_x, np.cross(e_y, e_z), atol=1e-15)
            d = allegro.distal_direction(f, q)
            assert abs(float(d @ e_y)) < 1e-12  # the distal link stays in the finger plane


@pytest.mark.parametrize("source", ["prototype", "allegro-right"])
def test_pad_normal_is_perpendicular_unit_and_in_plane(source: str) -> None:
    hand = load_hand(source)
    rng = np.random.default_rng(4)
    for q in random_q(hand, rng, 20):
        for f in hand.fingers:
            if not hand.is_paper_structured(f):
                continue
            n = hand.pad_normal(f, q)
            d = hand.distal_direction(f, q)
            e_x, e_y, e_z = hand.finger_axes(f, q)
            omega = hand.distal_angle(f, q)
            assert np.linalg.norm(n) == pytest.approx(1.0, abs=1e-15)
            assert abs(float(n @ d)) < 1e-15 and abs(float(n @ e_y)) < 1e-15
            # The documented closed form: the front of the finger, turned with the distal link.
            assert np.allclose(n, math.sin(omega) * e_x - math.cos(omega) * e_z, atol=1e-15)


def test_pad_normals_face_each_other_at_the_papers_start(proto: Hand) -> None:
    """70 mm sphere between the fingertips, distal phalanges parallel (vertical): n_A = −n_B = +x."""
    radius, height = 0.035, 0.10  # sphere radius [m] (the paper's 70 mm sphere); our centre height [m]
    q = proto.neutral()
    for f, x in zip(proto.fingers, (-radius, radius), strict=True):
        sol = closed_form(proto, f, [x, 0.0, height], math.pi / 2).solution
        assert sol.within_limits
        q = sol.apply(proto, q)
    c = proto.contact_points(q)
    assert np.allclose(c["A"], [-radius, 0, height], atol=1e-12)
    assert np.allclose(c["B"], [radius, 0, height], atol=1e-12)
    assert np.allclose(proto.distal_direction("A", q), proto.distal_direction("B", q), atol=1e-12)
    n_a, n_b = proto.pad_normal("A", q), proto.pad_normal("B", q)
    towards_b = (c["B"] - c["A"]) / np.linalg.norm(c["B"] - c["A"])
    assert np.allclose(n_a, towards_b, atol=1e-12) and np.allclose(n_b, -towards_b, atol=1e-12)
    centre = np.array([0.0, 0.0, height])
    assert float(n_a @ (centre - c["A"])) == pytest.approx(radius) and float(n_b @ (centre - c["B"])) == pytest.approx(
        radius
    )


def test_pad_normals_point_at_the_palm_axis_on_a_three_finger_hand() -> None:
    hand = load_hand(HandParameters(n_fingers=3))
    q = np.zeros(hand.nq)
    for f in hand.fingers:
        q[list(f.q_indices)] = [0.0, 0.4, 0.5, -0.9]  # θ2 + θ3 + θ4 = 0: distal link vertical
    data = fresh_fk(hand, q)
    for f in hand.fingers:
        base = data.oMi[f.joint_ids[0]].translation
        inward = -np.array([base[0], base[1], 0.0]) / math.hypot(base[0], base[1])
        assert np.allclose(hand.pad_normal(f, q), inward, atol=1e-12)


# ---------------------------------------------------------------------------- bad input


def finger_urdf(
    *,
    joint2: str = "revolute",
    l3: float = 0.04,
    lateral: float = 0.0,
    child3: str = "l3",
    limit2: bool = True,
    extra: str = "",
) -> str:
    """A one-finger hand with the prototype's structure, to be broken one way at a time."""
    lim = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'
    return f"""<?xml version="1.0"?>
<robot name="one_finger">
  <link name="palm"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="l4"/><link name="tip"/>{extra}
  <joint name="j1" type="revolute"><parent link="palm"/><child link="l1"/>
    <axis xyz="0 0 1"/>{lim}</joint>
  <joint name="j2" type="{joint2}"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.02"/><axis xyz="0 1 0"/>{lim if limit2 else ""}</joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="{child3}"/>
    <origin xyz="0 0 0.05"/><axis xyz="0 1 0"/>{lim}</joint>
  <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/>
    <origin xyz="0 {lateral} {l3}"/><axis xyz="0 1 0"/>{lim}</joint>
  <joint name="tip_joint" type="fixed"><parent link="l4"/><child link="tip"/><origin xyz="0 0 0.03"/></joint>
</robot>"""


def solve_neutral(hand: Hand) -> None:
    f = hand.fingers[0]
    q = hand.neutral() + 0.3
    closed_form(hand, f, hand.contact_points(q)[f.name], hand.distal_angle(f, q))


def test_the_unbroken_test_finger_is_paper_structured() -> None:
    hand = load_hand(finger_urdf())
    assert [f.name for f in hand.fingers] == ["tip"] and hand.is_paper_structured("tip")
    solve_neutral(hand)


def test_unparsable_xml() -> None:
    with pytest.raises(HandModelError, match=r"<URDF string>: not well-formed XML: .*line 1, column 31"):
        load_hand("<robot name='x'><link name='a'>")


def test_not_a_robot() -> None:
    with pytest.raises(HandModelError, match=r"expected a <robot> root element, got <sdf>"):
        load_hand("<sdf version='1.6'/>")


def test_missing_link_referenced_by_a_joint() -> None:
    with pytest.raises(
        FrameNotFound, match=r"joint 'j3': child link 'l3x' not found; available: l1, l2, l3, l4, palm, tip"
    ):
        load_hand(finger_urdf(child3="l3x"))


def test_missing_joint_leaves_two_roots() -> None:
    with pytest.raises(HandModelError, match=r"links 'palm', 'stray' have no parent joint.*is a joint missing"):
        load_hand(finger_urdf(extra='<link name="stray"/>'))


def test_revolute_joint_without_limits() -> None:
    with pytest.raises(HandModelError, match=r"joint 'j2' is revolute but has no <limit>"):
        load_hand(finger_urdf(limit2=False))


def test_prismatic_joint_in_a_finger_is_refused_by_the_closed_form() -> None:
    hand = load_hand(finger_urdf(joint2="prismatic"))  # a valid URDF: loading works
    assert not hand.is_paper_structured("tip")
    with pytest.raises(
        UnsupportedFingerStructure, match=r"finger 'tip': joint 'j2' is a JointModelP.*revolute"
    ) as info:
        solve_neutral(hand)
    assert info.value.joint == "j2" and info.value.finger == "tip"


def test_zero_length_link_is_refused() -> None:
    hand = load_hand(finger_urdf(l3=0.0))
    with pytest.raises(UnsupportedFingerStructure, match=r"joint 'j4' is 0\.000000 mm from 'j3'.*non-zero length"):
        hand.paper_finger("tip")


def test_lateral_offset_is_refused() -> None:
    hand = load_hand(finger_urdf(lateral=0.005))
    with pytest.raises(UnsupportedFingerStructure, match=r"joint 'j4' lies 5\.000000 mm off the finger plane"):
        solve_neutral(hand)


def test_allegro_thumb_is_refused_naming_its_joint(allegro: Hand) -> None:
    with pytest.raises(
        UnsupportedFingerStructure,
        match=r"finger 'thumb': joint 'joint_14\.0' has an axis at 1\.57 rad \(90\.0000 deg\) to the flexion axis "
        r"of 'joint_13\.0'",
    ) as info:
        closed_form(allegro, "thumb", [0.0, 0.0, 0.1], 0.0)
    assert info.value.joint == "joint_14.0"


def test_unknown_finger_lists_the_fingers(allegro: Hand) -> None:
    with pytest.raises(FrameNotFound, match=r"finger 'pinky' not found; available: index, middle, ring, thumb") as info:
        allegro.finger("pinky")
    assert info.value.available == ["index", "middle", "ring", "thumb"]
    with pytest.raises(FrameNotFound, match=r"finger 'pinky'"):
        allegro.distal_angle("pinky", np.zeros(16))


def test_unknown_tip_frame() -> None:
    with pytest.raises(FrameNotFound, match=r"tip frame 'C_contact' not found; available: .*B_contact"):
        load_hand("prototype", tips=["A_contact", "C_contact"])


def test_nonexistent_file(tmp_path: Path) -> None:
    missing = tmp_path / "no_such_hand.urdf"
    with pytest.raises(
        HandModelError, match=r"no URDF file at .*no_such_hand\.urdf.*prototype, allegro-right, allegro-left"
    ):
        load_hand(missing)


def test_wrong_length_q(proto: Hand) -> None:
    with pytest.raises(InvalidInput, match=r"q: expected shape \(8,\) or \(N, 8\) .*A_joint1.*got \(7,\)"):
        proto.contact_points(np.zeros(7))
    with pytest.raises(InvalidInput, match=r"q: expected shape \(8,\) \(joints"):
        proto.distal_angle("A", np.zeros((2, 8)))


def test_nan_in_q(proto: Hand) -> None:
    q = proto.neutral()
    q[5] = np.nan
    with pytest.raises(InvalidInput, match=r"q: expected finite values, got nan at index \(5,\)"):
        proto.contact_points(q)
    with pytest.raises(InvalidInput, match=r"expected finite values, got inf at index \(1, 2\)"):
        proto.contact_points(np.where(np.arange(16).reshape(2, 8) == 10, np.inf, 0.0))
