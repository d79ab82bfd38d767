"""Loading hands as their URDFs are written (issue 10 §1, issue 14 §1–2).

Test hands come from the generator (a wrist to lock, a mimic-coupled distal joint, three-joint
fingers, a thumb opposing three fingers, a tip on the joint, flexion frames written with
``1.5707`` for π/2, a mirrored sign convention), both Allegro hands, and two third-party hands
vendored under tests/data/ (Dexmate F5D6 from dexmate-urdf 0.8.4, TriFinger Pro from
robot-properties-fingers 2.0.2). Every kinematic check compares with an independent path:
Pinocchio on a model built here from the URDF (without graspopt's loader, and for mimic and
locked joints on the *full* model with the coupled or locked values written in).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from graspopt.errors import FrameNotFound, HandModelError, InvalidInput
from graspopt.model.generator import PROTOTYPE, HandParameters, hand_urdf
from graspopt.model.hand import Hand, load_hand
from graspopt.model.structure import joint_axis
from graspopt.model.tips import DEFAULT_TIP_RADIUS
from graspopt.model.urdf_checks import MAX_JOINTS, MAX_LINKS, MAX_URDF_BYTES

DATA = Path(__file__).resolve().parents[1] / "data"
F5D6 = DATA / "dexmate_f5d6" / "f5d6_right.urdf"
TRIFINGER = DATA / "trifinger_pro" / "trifingerpro.urdf"
TRIFINGER_TIPS = {f"f{k}": f"finger_tip_link_{k}" for k in (0, 120, 240)}


def random_q(hand: Hand, seed: int, n: int = 20) -> np.ndarray:
    return np.random.default_rng(seed).uniform(hand.lower, hand.upper, size=(n, hand.nq))


def assert_contacts_match(hand: Hand, model: pin.Model, qs: np.ndarray, to_full) -> None:
    """Contact points of ``hand`` at q equal Pinocchio's on ``model`` at ``to_full(q)``, 1e-12 m."""
    data = model.createData()
    batch = hand.contact_points(qs)
    for i, q in enumerate(qs):
        pin.framesForwardKinematics(model, data, to_full(q))
        for f in hand.fingers:
            expected = data.oMf[model.getFrameId(f.contact_frame)].translation
            assert np.allclose(batch[f.name][i], expected, atol=1e-12), (f.name, i)


# ---------------------------------------------------------------------------- generated hands


def test_wrist_is_refused_naming_lock_then_locked_at_a_value_matches_the_full_model() -> None:
    urdf = hand_urdf(HandParameters(wrist=True))
    with pytest.raises(HandModelError, match=r"moving joint\(s\) 'wrist'.*lock=\{'wrist': 0.0\}.*--lock wrist=0"):
        load_hand(urdf)
    hand = load_hand(urdf, lock={"wrist": 0.3})
    assert hand.nq == 8 and "wrist" not in hand.joint_names and hand.locked == {"wrist": 0.3}
    assert all(hand.is_paper_structured(f) for f in hand.fingers)
    full = pin.buildModelFromXML(urdf)
    w = full.joints[full.getJointId("wrist")].idx_q

    def to_full(q: np.ndarray) -> np.ndarray:
        out = np.insert(q, w, 0.3)
        return out

    assert_contacts_match(hand, full, random_q(hand, 1), to_full)
    at_zero, proto = load_hand(urdf, lock=["wrist"]), load_hand("prototype")
    for q in random_q(proto, 10, 5):
        assert all(np.allclose(at_zero.contact_points(q)[f], proto.contact_points(q)[f], atol=1e-15) for f in "AB")


def test_mimic_distal_joint_follows_its_leader_and_q_holds_independent_joints() -> None:
    urdf = hand_urdf(HandParameters(mimic_distal=-0.8))
    assert urdf.count("<mimic") == 2
    hand = load_hand(urdf)
    assert hand.nq == 6
    for f in hand.fingers:
        assert f.joint_names == tuple(f"{f.name}_joint{i}" for i in (1, 2, 3))
        assert f.mimic_joint_names == (f"{f.name}_joint4",)
        assert not hand.is_paper_structured(f)  # 3 independent joints: the NLP's
    # Independent path: the URDF without mimic, joint 4 set to -0.8 q3 by hand.
    free = pin.buildModelFromXML(urdf, mimic=False)
    assert free.nq == 8

    def to_full(q: np.ndarray) -> np.ndarray:
        out = []
        for k in range(2):
            q1, q2, q3 = q[3 * k : 3 * k + 3]
            out += [q1, q2, q3, -0.8 * q3]
        return np.array(out)

    assert_contacts_match(hand, free, random_q(hand, 2), to_full)
    # Jacobian: Pinocchio's mimic model (d p / d q3 includes joint 4's motion).
    q = random_q(hand, 3, 1)[0]
    eps = 1e-6
    for f in hand.fingers:
        jac = hand.contact_jacobian(f, q)
        for i in f.q_indices:
            dq = np.zeros(hand.nq)
            dq[i] = eps
            fd = (hand.contact_points(q + dq)[f.name] - hand.contact_points(q - dq)[f.name]) / (2 * eps)
            assert np.allclose(jac[:, i], fd, atol=1e-8)


def test_leader_limits_are_narrowed_so_the_follower_stays_inside_its_own() -> None:
    hand = load_hand(hand_urdf(HandParameters(mimic_distal=2.0)))
    lo4, hi4 = PROTOTYPE.limits[3]
    lo3, hi3 = PROTOTYPE.limits[2]
    i = hand.joint_names.index("A_joint3")
    assert hand.lower[i] == pytest.approx(max(lo3, lo4 / 2.0))
    assert hand.upper[i] == pytest.approx(min(hi3, hi4 / 2.0))


def test_three_joint_fingers_with_the_yaw_kept_span_space_by_pinocchio_fk() -> None:
    from graspopt.planning.stops import _jacobian

    hand = load_hand(HandParameters(finger_joints=3, fixed_joint=4))
    assert [f.joint_names for f in hand.fingers] == [(f"{n}_joint1", f"{n}_joint2", f"{n}_joint3") for n in "AB"]
    rng = np.random.default_rng(5)
    for _ in range(5):
        q = hand.lower + rng.random(hand.nq) * (hand.upper - hand.lower)
        for f in "AB":
            sv = np.linalg.svd(_jacobian(hand, f, q), compute_uv=False)
            assert sv[2] > 1e-4 * sv[0]  # full rank: not the planar finger of fixed_joint=1
    with pytest.raises(InvalidInput, match="fixed_joint: expected 1, 2, 3 or 4, got 5"):
        HandParameters(finger_joints=3, fixed_joint=5)
    with pytest.raises(InvalidInput, match="fixed and coupled"):
        HandParameters(finger_joints=3, fixed_joint=4, mimic_distal=-1.0)


def test_three_joint_fingers_load_and_go_to_the_nlp() -> None:
    hand = load_hand(HandParameters(finger_joints=3))
    assert hand.nq == 6
    assert [f.joint_names for f in hand.fingers] == [(f"{n}_joint2", f"{n}_joint3", f"{n}_joint4") for n in "AB"]
    for f in hand.fingers:
        assert not hand.is_paper_structured(f)
        with pytest.raises(Exception, match="3 joints"):
            hand.paper_finger(f)


def test_a_thumb_opposing_three_fingers() -> None:
    hand = load_hand(HandParameters(n_fingers=4, thumb=True))
    assert [f.name for f in hand.fingers] == list("ABCD")
    assert all(hand.is_paper_structured(f) for f in hand.fingers)
    q = np.zeros(hand.nq)
    normals = {f.name: hand.pad_normal(f, q) for f in hand.fingers}
    assert np.allclose(normals["A"], [1, 0, 0])  # the thumb faces +x ...
    for name in "BCD":
        assert np.allclose(normals[name], [-1, 0, 0])  # ... the others face it
    ys = sorted(hand.contact_points(q)[n][1] for n in "BCD")
    assert np.allclose(np.diff(ys), 0.035)


def test_a_tip_on_the_joint_is_refused_naming_tips_and_an_offset_gives_the_contact_point() -> None:
    params = HandParameters(tip_on_joint=True)
    with pytest.raises(HandModelError, match=r"sits on joint 'A_joint4' \(0 mm.*tips=\{'A_link4': \('A_link4', "):
        load_hand(params)
    tips = {f: (f"{f}_link4", (0.0, 0.0, PROTOTYPE.l4)) for f in "AB"}
    hand = load_hand(params, tips=tips)
    proto = load_hand("prototype")
    assert [f.contact_frame for f in hand.fingers] == ["A_contact", "B_contact"]  # frames graspopt added
    qs = random_q(proto, 4)
    for name in "AB":
        assert np.allclose(hand.contact_points(qs)[name], proto.contact_points(qs)[name], atol=1e-15)
        assert np.allclose(hand.pad_normal(name, qs[0]), proto.pad_normal(name, qs[0]), atol=1e-15)
    # The pad sphere is on link 4 itself: its radius is the hand's.
    assert all(f.tip_radius == PROTOTYPE.fingertip_radius for f in hand.fingers)
    assert hand.fingers[0].tip_radius_source == "collision sphere of 'A_link4'"


def test_axes_written_with_1_5707_for_half_pi_load_with_their_fk() -> None:
    urdf = hand_urdf(HandParameters(angle_decimals=4))
    hand = load_hand(urdf)
    model = pin.buildModelFromXML(urdf)
    # joint 2's axis is x turned by 1.5707 about z, joint 3's is y: 9.63e-5 rad apart
    data = model.createData()
    pin.forwardKinematics(model, data, np.zeros(model.nq))
    a2, a3 = (data.oMi[j].rotation @ joint_axis(model, j) for j in map(model.getJointId, ["A_joint2", "A_joint3"]))
    assert math.acos(float(a2 @ a3)) == pytest.approx(math.pi / 2 - 1.5707, rel=1e-6)
    assert_contacts_match(hand, model, random_q(hand, 5), lambda q: q)


def test_mirrored_sign_convention_gives_the_same_pad_normal() -> None:
    """Flexion axes written as -y with negated limits: same hand, same pads, at the mirrored q."""
    proto = load_hand("prototype")
    mirrored = load_hand(HandParameters(mirrored=True))
    assert [f.closing_sign for f in mirrored.fingers] == [-1, -1]
    assert [f.closing_sign for f in proto.fingers] == [1, 1]
    flip = np.array([1, -1, -1, -1] * 2, dtype=float)
    assert np.allclose(mirrored.lower, np.where(flip < 0, -proto.upper, proto.lower))
    for q in random_q(proto, 6):
        for name in "AB":
            assert np.allclose(mirrored.contact_points(q * flip)[name], proto.contact_points(q)[name], atol=1e-14)
            assert np.allclose(mirrored.pad_normal(name, q * flip), proto.pad_normal(name, q), atol=1e-14)


def test_pads_face_each_other_across_the_palm() -> None:
    """Independent of the closing-sign rule: at mid-range, each pad faces the opposing fingers."""
    for source in ["prototype", HandParameters(mirrored=True), HandParameters(n_fingers=4, thumb=True)]:
        hand = load_hand(source)
        q = hand.neutral()
        points = hand.contact_points(q)
        for f in hand.fingers:
            others = [points[g.name] for g in hand.fingers if g.name != f.name]
            assert float(hand.pad_normal(f, q) @ (np.mean(others, axis=0) - points[f.name])) > 0, (source, f.name)


# ---------------------------------------------------------------------------- real hands


@pytest.mark.parametrize("side", ["right", "left"])
def test_allegro_tip_radius_comes_from_its_collision_sphere(side: str) -> None:
    hand = load_hand(f"allegro-{side}")
    for f in hand.fingers:
        assert f.tip_radius == 0.012
        assert f.tip_radius_source == f"collision sphere of {f.contact_frame!r}"
        assert f.closing_sign == 1


def test_prototype_tip_radius_is_its_pad() -> None:
    hand = load_hand("prototype")
    assert [f.tip_radius for f in hand.fingers] == [PROTOTYPE.fingertip_radius] * 2
    assert [f.mimic_joint_names for f in hand.fingers] == [(), ()]


def test_dexmate_f5d6_loads_with_its_mimic_joints() -> None:
    hand = load_hand(F5D6)
    assert hand.nq == 6
    assert [f.name for f in hand.fingers] == ["R_ff_tip", "R_lf_tip", "R_mf_tip", "R_rf_tip", "R_th_tip"]
    thumb = hand.finger("R_th_tip")
    assert thumb.joint_names == ("R_th_j0", "R_th_j1") and thumb.mimic_joint_names == ("R_th_j2",)
    assert hand.finger("R_ff_tip").tip_radius == 0.01187  # the collision sphere nearest the tip
    assert not any(hand.is_paper_structured(f) for f in hand.fingers)
    assert all(f.closing_sign == -1 for f in hand.fingers)  # flexes by negative turns about +y
    # Independent path: Pinocchio without mimic, each follower written in from the URDF's <mimic>.
    free = pin.buildModelFromXML(F5D6.read_text(), mimic=False)
    couplings = {
        "R_th_j2": ("R_th_j1", 1.35316, 0.00765),
        "R_ff_j2": ("R_ff_j1", 1.13028, -0.00053),
        "R_mf_j2": ("R_mf_j1", 1.13311, -0.00079),
        "R_rf_j2": ("R_rf_j1", 1.12935, 0.00065),
        "R_lf_j2": ("R_lf_j1", 1.15037, 0.00186),
    }

    def to_full(q: np.ndarray) -> np.ndarray:
        out = np.zeros(free.nq)
        for name in hand.joint_names:
            out[free.joints[free.getJointId(name)].idx_q] = q[hand.joint_names.index(name)]
        for follower, (leader, m, o) in couplings.items():
            out[free.joints[free.getJointId(follower)].idx_q] = m * q[hand.joint_names.index(leader)] + o
        return out

    assert_contacts_match(hand, free, random_q(hand, 7), to_full)
    # The thumb's leader is narrowed so its follower stays in [-0.4298, 0.2731].
    i = hand.joint_names.index("R_th_j1")
    assert hand.lower[i] == pytest.approx((-0.4298 - 0.00765) / 1.35316)
    assert hand.upper[i] == pytest.approx(0.1834)


def test_trifinger_pro_needs_its_tips_named_and_then_loads() -> None:
    with pytest.raises(HandModelError, match=r"name the fingertips: tips=\['finger_tip_link_0', 'finger_tip_link_120'"):
        load_hand(TRIFINGER)
    hand = load_hand(TRIFINGER, tips=TRIFINGER_TIPS)
    assert hand.nq == 9
    for f in hand.fingers:
        assert len(f.joint_names) == 3 and not hand.is_paper_structured(f)
        assert f.tip_radius == DEFAULT_TIP_RADIUS and f.tip_radius_source.startswith("default")
    model = pin.buildModelFromUrdf(str(TRIFINGER))
    assert_contacts_match(hand, model, random_q(hand, 8), lambda q: q)


# ---------------------------------------------------------------------------- named errors


def _urdf(joints: str, links: str = "") -> str:
    base = '<link name="palm"/><link name="l1"/><link name="l2"/>' + links
    return f'<robot name="t">{base}{joints}</robot>'


_LIMIT = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'


def _rev(name: str, parent: str, child: str, axis: str = "0 1 0", extra: str = "") -> str:
    return (
        f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="0 0 0.05"/><axis xyz="{axis}"/>{_LIMIT}{extra}</joint>'
    )


@pytest.mark.parametrize("axis", ["0 0 0", "0 1e-300 0", "0 nan 0", "1e-7 0 0"])
def test_a_zero_axis_is_refused_at_load(axis: str) -> None:
    with pytest.raises(HandModelError, match=r"joint 'j2' has <axis xyz='.*'> .* no direction"):
        load_hand(_urdf(_rev("j1", "palm", "l1") + _rev("j2", "l1", "l2", axis)))


@pytest.mark.parametrize(
    ("extra", "error", "match"),
    [
        ('<mimic joint="nope"/>', FrameNotFound, r"<mimic joint>.*'nope'"),
        ('<mimic joint="j2"/>', HandModelError, r"'j2' mimics itself"),
        ('<mimic joint="j1" multiplier="0"/>', HandModelError, r"non-zero multiplier"),
        ('<mimic joint="j1" multiplier="inf"/>', HandModelError, r"finite"),
    ],
)
def test_malformed_mimic_is_refused(extra: str, error: type, match: str) -> None:
    with pytest.raises(error, match=match):
        load_hand(_urdf(_rev("j1", "palm", "l1") + _rev("j2", "l1", "l2", extra=extra)))


def test_a_mimic_of_a_mimic_is_refused_naming_the_leader() -> None:
    joints = (
        _rev("j1", "palm", "l1")
        + _rev("j2", "l1", "l2", extra='<mimic joint="j1"/>')
        + _rev("j3", "l2", "l3", extra='<mimic joint="j2"/>')
    )
    with pytest.raises(HandModelError, match=r"'j3' mimics 'j2', itself a mimic joint of 'j1'; make 'j3' mimic 'j1'"):
        load_hand(_urdf(joints, '<link name="l3"/>'))


def test_locking_errors_are_named() -> None:
    urdf = hand_urdf(HandParameters(wrist=True, mimic_distal=1.0))
    with pytest.raises(FrameNotFound, match="'elbow'"):
        load_hand(urdf, lock=["elbow"])
    with pytest.raises(InvalidInput, match=r"lock\['wrist'\] = 2 rad is outside the joint's limits"):
        load_hand(urdf, lock={"wrist": 2.0})
    with pytest.raises(InvalidInput, match=r"'A_joint4' mimics 'A_joint3'.*lock 'A_joint3' instead"):
        load_hand(urdf, lock=["wrist", "A_joint4"])
    with pytest.raises(InvalidInput, match=r"lock\['wrist'\]: expected a finite value"):
        load_hand(urdf, lock={"wrist": math.nan})
    with pytest.raises(InvalidInput, match="lock: expected joint names"):
        load_hand(urdf, lock="wrist")  # type: ignore[arg-type]


def test_locking_a_leader_locks_its_follower() -> None:
    urdf = hand_urdf(HandParameters(mimic_distal=1.0))
    hand = load_hand(urdf, lock={"A_joint3": 0.2})
    assert hand.finger("A").joint_names == ("A_joint1", "A_joint2") and hand.finger("A").mimic_joint_names == ()
    free = pin.buildModelFromXML(urdf, mimic=False)

    def to_full(q: np.ndarray) -> np.ndarray:
        return np.concatenate([q[:2], [0.2, 0.2], q[2:5], [q[4]]])

    assert_contacts_match(hand, free, random_q(hand, 9), to_full)


def test_a_floating_base_is_refused_naming_lock_and_locks_at_the_identity() -> None:
    urdf = (
        hand_urdf(PROTOTYPE)
        .replace('<robot name="two_finger_hand">', '<robot name="f">')
        .replace(
            '<link name="palm">',
            '<link name="world"/><joint name="float" type="floating"><parent link="world"/><child link="palm"/>'
            '</joint><link name="palm">',
        )
    )
    with pytest.raises(HandModelError, match=r"'float' .*JointModelFreeFlyer.*lock=\['float'\]"):
        load_hand(urdf)
    hand = load_hand(urdf, lock=["float"])
    assert np.allclose(hand.contact_points(np.zeros(8))["A"], load_hand("prototype").contact_points(np.zeros(8))["A"])
    with pytest.raises(InvalidInput, match="can only be locked at 0"):
        load_hand(urdf, lock={"float": 0.1})


def test_a_finger_with_no_joint_of_its_own_names_tips() -> None:
    with pytest.raises(HandModelError, match=r"finger 'x': its tip 'B_link4' has no joint of its own.*tips="):
        load_hand("prototype", tips={"x": "B_link4", "y": "B_contact"})


def test_a_tip_link_named_like_a_joint_resolves_to_the_link() -> None:
    urdf = _urdf(_rev("j1", "palm", "l1") + _rev("l2", "l1", "l2"), "")
    urdf = urdf.replace('<link name="l2"/>', '<link name="l2"/><link name="tip"/>').replace(
        "</robot>",
        '<joint name="tip" type="fixed"><parent link="l2"/><child link="tip"/><origin xyz="0 0 0.03"/></joint></robot>',
    )
    hand = load_hand(urdf)  # a link and a joint both named 'tip' (and 'l2')
    assert [f.contact_frame for f in hand.fingers] == ["tip"]
    assert np.allclose(hand.frame_placement("tip", np.zeros(2)).translation, [0, 0, 0.13])


def test_duplicate_links_or_joints_are_refused() -> None:
    with pytest.raises(HandModelError, match="two links are named 'l1'"):
        load_hand(_urdf(_rev("j1", "palm", "l1"), '<link name="l1"/>'))
    with pytest.raises(HandModelError, match="two joints are named 'j1'"):
        load_hand(_urdf(_rev("j1", "palm", "l1") + _rev("j1", "l1", "l2")))


def test_tips_are_checked() -> None:
    with pytest.raises(InvalidInput, match=r"tips\['A'\]: expected a frame name or \(link, \(x, y, z\)\)"):
        load_hand("prototype", tips={"A": ("A_link4", (0, 0))})
    with pytest.raises(FrameNotFound, match="'nope'"):
        load_hand("prototype", tips={"A": ("nope", (0, 0, 0.03))})


# ---------------------------------------------------------------------------- size limits


def _chain(n: int) -> str:
    links = "".join(f'<link name="l{i}"/>' for i in range(n + 1))
    joints = "".join(_rev(f"j{i}", f"l{i}", f"l{i + 1}") for i in range(n))
    return f'<robot name="c">{links}{joints}</robot>'


def test_hands_over_the_size_limits_are_refused_before_parsing(tmp_path: Path) -> None:
    with pytest.raises(HandModelError, match=rf"{MAX_LINKS + 5} links; graspopt loads hands of at most {MAX_LINKS}"):
        load_hand(_chain(MAX_LINKS + 4))  # 4000 would segfault Pinocchio's parser
    many = "".join(_rev(f"k{i}", "l0", "l1") for i in range(MAX_JOINTS))
    with pytest.raises(
        HandModelError, match=rf"{MAX_JOINTS + 2} moving joints; graspopt loads hands of at most {MAX_JOINTS}"
    ):
        load_hand(_chain(2).replace("</robot>", many + "</robot>"))
    with pytest.raises(HandModelError, match=rf"{MAX_LINKS + 1} links"):
        load_hand(
            _chain(2).replace("</robot>", "".join(f'<link name="x{i}"/>' for i in range(MAX_LINKS - 2)) + "</robot>")
        )
    big = tmp_path / "big.urdf"
    big.write_text(_chain(1) + " " * MAX_URDF_BYTES)
    with pytest.raises(HandModelError, match=rf"{big.stat().st_size} bytes; graspopt reads at most {MAX_URDF_BYTES}"):
        load_hand(big)
    with pytest.raises(HandModelError, match="bytes"):
        load_hand(_chain(1) + " " * MAX_URDF_BYTES)
    with pytest.raises(HandModelError, match="XML entities"):
        load_hand('<?xml version="1.0"?><!DOCTYPE r [<!ENTITY a "aaaa">]>' + _chain(1))


def test_a_chain_at_the_joint_limit_still_loads() -> None:
    hand = load_hand(_chain(MAX_JOINTS), tips={"tip": (f"l{MAX_JOINTS}", (0.0, 0.0, 0.01))})
    assert hand.nq == MAX_JOINTS


def test_a_mirrored_hand_is_solved_by_the_closed_form_at_the_mirrored_q() -> None:
    """Same hand in the opposite sign convention: same front, and the closed form gives the mirrored q."""
    from graspopt.solvers.closed_form import closed_form

    proto, mirrored = load_hand("prototype"), load_hand(HandParameters(mirrored=True))
    flip = np.array([1, -1, -1, -1] * 2, dtype=float)
    for name in "AB":
        a, b = proto.paper_finger(name), mirrored.paper_finger(name)
        assert np.allclose(a.e_x, b.e_x) and np.allclose(a.e_y, b.e_y) and b.signs == (-1, -1, -1)
    for q in random_q(proto, 11, 10):
        for name in "AB":
            assert mirrored.distal_angle(name, q * flip) == pytest.approx(proto.distal_angle(name, q), abs=1e-14)
            c, w = proto.contact_points(q)[name], proto.distal_angle(name, q)
            sol_p = closed_form(proto, name, c, w, q_near=q).solution
            sol_m = closed_form(mirrored, name, c, w, q_near=q * flip).solution
            idx = list(proto.finger(name).q_indices)
            assert np.allclose(sol_m.q, sol_p.q * flip[idx], atol=1e-12)
