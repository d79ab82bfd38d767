"""URDFs urdfdom would log about are refused in Python first, and urdfdom never writes to stderr."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from graspopt.errors import HandModelError
from graspopt.model.hand import load_hand
from graspopt.model.urdf_rules import pinocchio_urdf

LIMIT = '<limit lower="-1" upper="1" effort="1" velocity="1"/>'


def joint_urdf(extra: str, kind: str = "revolute", robot: str = 'name="r"') -> str:
    """One joint ``j`` base -> tip, and a pad 50 mm off its axis (a fingertip load_hand accepts)."""
    return (
        f'<robot {robot}><link name="base"/><link name="tip"/><link name="pad"/>'
        f'<joint name="j" type="{kind}"><parent link="base"/><child link="tip"/>{extra}</joint>'
        '<joint name="pad_joint" type="fixed"><parent link="tip"/><child link="pad"/>'
        '<origin xyz="0.05 0 0"/></joint></robot>'
    )


def link_urdf(body: str) -> str:
    return joint_urdf('<axis xyz="0 0 1"/>' + LIMIT).replace('<link name="base"/>', f'<link name="base">{body}</link>')


# Where graspopt.model has a second, earlier check of the same element, the patterns name only the
# joint, the attribute and the value, so that either message passes.
BAD = [
    (joint_urdf('<axis xyz="0 0 abc"/>' + LIMIT), r"joint 'j'.*axis xyz.*'0 0 abc'"),
    (joint_urdf('<axis xyz="0 1"/>' + LIMIT), r"joint 'j'.*axis xyz.*'0 1'"),
    (joint_urdf('<axis xyz="0 0 nan"/>' + LIMIT), r"joint 'j'.*axis xyz.*0 0 nan"),
    (joint_urdf('<axis xyz="0 0 1e400"/>' + LIMIT), r"joint 'j'.*axis xyz.*0 0 1e400"),
    (joint_urdf('<axis xyz="0 0 0x1"/>' + LIMIT), r"joint 'j'.*axis xyz.*0 0 0x1"),
    (joint_urdf('<origin xyz="0 0 x"/><axis xyz="0 0 1"/>' + LIMIT), r"<origin xyz>: .* got '0 0 x'"),
    (joint_urdf('<origin rpy="a 0 0"/><axis xyz="0 0 1"/>' + LIMIT), r"<origin rpy>"),
    (joint_urdf('<limit lower="abc" upper="1" effort="1" velocity="1"/>'), r"joint 'j'.*lower.*'abc'"),
    (joint_urdf('<limit lower="-1 " upper="1" effort="1" velocity="1"/>'), r"joint 'j'.*lower.*'-1 '"),
    (joint_urdf('<limit lower="-inf" upper="1" effort="1" velocity="1"/>'), r"joint 'j'.*lower.*'-inf'"),
    (joint_urdf('<limit lower="-1" upper="1"/>'), r"<limit effort> is missing"),
    (joint_urdf('<limit lower="-1" upper="1" effort="1"/>'), r"<limit velocity> is missing"),
    (joint_urdf(LIMIT, kind="hinge"), r"expected a type among revolute, .* got 'hinge'"),
    (joint_urdf(LIMIT + "<mimic/>"), r"joint 'j'.*<mimic"),
    (
        joint_urdf('<axis xyz="0 0 1"/>' + LIMIT).replace(
            '<joint name="pad_joint" type="fixed">',
            '<joint name="pad_joint" type="revolute"><axis xyz="0 0 1"/>'
            + LIMIT
            + '<mimic joint="j" multiplier="two"/>',
        ),
        r"joint 'pad_joint'.*mimic multiplier.*'two'",
    ),
    (joint_urdf(LIMIT + '<dynamics damping="x"/>'), r"<dynamics damping>"),
    (joint_urdf(LIMIT + "<dynamics/>"), r"<dynamics> has neither damping nor friction"),
    (joint_urdf(LIMIT + '<calibration rising="x"/>'), r"<calibration rising>"),
    (joint_urdf(LIMIT + "<safety_controller/>"), r"<safety_controller k_velocity> is missing"),
    (joint_urdf(LIMIT, robot=""), r"<robot> has no name attribute"),
    (joint_urdf(LIMIT, robot='name="r" version="2.0"'), r"<robot version>: expected '1.0', '1.1' or '1.2'"),
    (joint_urdf(LIMIT, robot='name="r" version="x"'), r"<robot version>"),
    (
        link_urdf('<inertial><mass value="x"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>'),
        r"link 'base': <mass value>: expected a finite number, got 'x'",
    ),
    (link_urdf('<inertial><mass value="1"/></inertial>'), r"link 'base': <inertial> has no <inertia"),
    (link_urdf('<inertial><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>'), r"no <mass"),
    (
        link_urdf('<inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0"/></inertial>'),
        r"<inertia izz> is missing",
    ),
    ('<robot name="r"><link/></robot>', r"a <link> has no name attribute"),
    ('<robot name="r"/>', r"the URDF has no <link>"),
    ('<robot name="r"><link name="a"/><link name="a"/></robot>', r"two links are named 'a'"),
    (
        '<robot name="r"><link name="a"/><link name="b"/><joint type="fixed"><parent link="a"/><child link="b"/>'
        "</joint></robot>",
        r"a <joint> has no name attribute",
    ),
    (
        '<robot name="r"><link name="a"/><link name="b"/><link name="c"/>'
        '<joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>'
        '<joint name="j" type="fixed"><parent link="a"/><child link="c"/></joint></robot>',
        r"two joints are named 'j'",
    ),
    (
        '<robot name="r"><link name="a"/><link name="b"/><link name="c"/>'
        '<joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>'
        '<joint name="k" type="fixed"><parent link="c"/><child link="b"/></joint>'
        '<joint name="m" type="fixed"><parent link="a"/><child link="c"/></joint></robot>',
        r"link 'b' is the child of two joints, 'j' and 'k'",
    ),
    (
        '<robot name="r"><link name="a"/><link name="b"/>'
        '<joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>'
        '<joint name="k" type="fixed"><parent link="b"/><child link="a"/></joint></robot>',
        r"no root link",
    ),
]


@pytest.mark.parametrize(("xml", "match"), BAD)
def test_what_urdfdom_would_log_about_is_a_named_error_and_stderr_stays_empty(xml, match, capfd) -> None:
    with pytest.raises(HandModelError, match=match):
        load_hand(xml)
    out, err = capfd.readouterr()  # file-descriptor level: urdfdom writes through std::cerr
    assert out == "" and err == ""


@pytest.mark.parametrize(
    "body",
    [
        '<collision><geometry><capsule radius="0.1" length="0.2"/></geometry></collision>',
        '<collision><geometry><cone radius="0.1"/></geometry></collision>',
        "<visual><geometry><mesh/></geometry></visual>",
        '<visual><geometry><sphere radius="x"/></geometry></visual>',
        '<visual><geometry><sphere radius="1"/></geometry><material/></visual>',
        '<visual><geometry><box size="1 1"/></geometry></visual>',
    ],
)
def test_geometry_urdfdom_cannot_read_is_left_out_of_the_kinematics_silently(body, capfd) -> None:
    hand = load_hand(link_urdf(body))
    assert hand.joint_names == ("j",)
    assert capfd.readouterr() == ("", "")


def test_valid_numbers_urdfdom_accepts_still_load(capfd) -> None:
    # leading white space, '+', '1.' and '.5', spaces between components, a tiny number
    xml = joint_urdf('<axis xyz="  0 1e-400  1 "/><limit lower=" -1." upper="+.5e0" effort="1" velocity="1"/>')
    hand = load_hand(xml)
    assert hand.upper[0] == pytest.approx(0.5) and hand.lower[0] == pytest.approx(-1.0)
    assert capfd.readouterr() == ("", "")


@pytest.mark.parametrize("name", ["prototype", "allegro-right", "allegro-left"])
def test_the_model_without_visuals_is_the_same_model(name, capfd) -> None:
    hand = load_hand(name)
    text = hand.urdf.read_text()
    direct = pin.buildModelFromXML(text)
    assert "<visual" not in pinocchio_urdf(text, "x") and "<collision" not in pinocchio_urdf(text, "x")
    model = hand.model
    assert list(model.names) == list(direct.names) and model.nq == direct.nq
    assert [f.name for f in model.frames] == [f.name for f in direct.frames]
    for a, b in zip(model.jointPlacements, direct.jointPlacements, strict=True):
        assert np.array_equal(a.homogeneous, b.homogeneous)
    for a, b in zip(model.inertias, direct.inertias, strict=True):
        assert np.array_equal(a.toDynamicParameters(), b.toDynamicParameters())
    assert np.array_equal(model.lowerPositionLimit, direct.lowerPositionLimit)
    assert np.array_equal(model.upperPositionLimit, direct.upperPositionLimit)
    assert capfd.readouterr().err == ""
