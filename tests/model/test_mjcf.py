"""Hands written in MJCF, through Pinocchio's MJCF parser (issue 10 §1), against the URDF load."""

from __future__ import annotations

import numpy as np
import pytest

from graspopt import load_hand
from graspopt.errors import HandModelError
from graspopt.model.generator import PROTOTYPE, hand_urdf
from graspopt.model.hand import BUILTIN_HANDS
from graspopt.model.mjcf import is_mjcf


def _mujoco_mjcf(urdf_text: str) -> str:
    """MuJoCo's own MJCF of a URDF: compiled by its URDF importer, written back by MjSpec.to_xml()
    (the spec's mj_saveLastXML, without MuJoCo's process-wide "last model")."""
    mujoco = pytest.importorskip("mujoco")
    from graspopt.sim.urdf_hand import _urdf_for_mujoco  # drops the visual meshes only

    spec = mujoco.MjSpec.from_string(_urdf_for_mujoco(urdf_text))
    spec.compile()
    return spec.to_xml()


def _worst_fk_difference(a, b, n: int = 200) -> tuple[float, float]:  # noqa: ANN001
    """Largest contact-point [m] and pad-normal difference of two loads of one hand, at seeded q."""
    perm = [a.joint_names.index(name) for name in b.joint_names]
    rng = np.random.default_rng(20261216)
    point = normal = 0.0
    for _ in range(n):
        q = rng.uniform(a.lower, a.upper)
        pa, pb = a.contact_points(q), b.contact_points(q[perm])
        for f in a.fingers:
            point = max(point, float(np.linalg.norm(pa[f.name] - pb[f.name])))
            normal = max(normal, float(np.linalg.norm(a.pad_normal(f.name, q) - b.pad_normal(f.name, q[perm]))))
    return point, normal


def test_prototype_mjcf_written_by_mujoco_matches_its_urdf_to_1e_12(tmp_path) -> None:  # noqa: ANN001
    text = _mujoco_mjcf(hand_urdf(PROTOTYPE))
    path = tmp_path / "prototype.xml"
    path.write_text(text)
    urdf = load_hand("prototype")
    for source in (path, text):  # a file, and the same MJCF as text
        hand = load_hand(source)
        assert [f.name for f in hand.fingers] == [f.name for f in urdf.fingers]
        assert set(hand.joint_names) == set(urdf.joint_names) and hand.params is None
        perm = [urdf.joint_names.index(n) for n in hand.joint_names]
        # MuJoCo writes 6 significant digits: -1.0472 for -pi/3.
        assert np.allclose(hand.lower, urdf.lower[perm], rtol=1e-5, atol=0)
        assert np.allclose(hand.upper, urdf.upper[perm], rtol=1e-5, atol=0)
        point, normal = _worst_fk_difference(urdf, hand)
        assert point <= 1e-12 and normal <= 1e-12
        assert all(hand.is_paper_structured(f) for f in ("A", "B"))


def test_allegro_mjcf_from_mujoco_matches_mujoco_exactly_and_the_urdf_to_its_rounding(tmp_path) -> None:  # noqa: ANN001
    urdf = load_hand("allegro-right")
    path = tmp_path / "allegro.xml"
    path.write_text(_mujoco_mjcf(urdf.urdf.read_text()))
    hand = load_hand(path, tips=dict(BUILTIN_HANDS["allegro-right"][1]))
    assert [f.tip_radius for f in hand.fingers] == [0.012] * 4  # the tip spheres, read from the geoms
    assert {f.name: f.joint_names for f in hand.fingers} == {f.name: f.joint_names for f in urdf.fingers}
    # Against MuJoCo's own kinematics of the same file: exact.
    mujoco = pytest.importorskip("mujoco")
    spec = mujoco.MjSpec.from_file(str(path))
    spec.compiler.balanceinertia = True  # the Allegro's inertias again (kinematics unaffected)
    model = spec.compile()
    data = mujoco.MjData(model)
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(50):
        q = rng.uniform(hand.lower, hand.upper)
        data.qpos[[model.joint(n).qposadr[0] for n in hand.joint_names]] = q
        mujoco.mj_kinematics(model, data)
        points = hand.contact_points(q)
        for f in hand.fingers:
            worst = max(worst, float(np.linalg.norm(data.xpos[model.body(f.contact_frame).id] - points[f.name])))
    assert worst <= 1e-12
    # Against the URDF: MuJoCo writes 6 significant digits (quat 0.999048 for rpy -0.0873), so
    # the two hands differ by that rounding, ~1e-7 m, and by no more.
    point, normal = _worst_fk_difference(urdf, hand)
    assert 1e-9 < point <= 1e-6 and normal <= 1e-5


_HAND = """<mujoco model="t">
  <worldbody>
    <body name="palm">{free}
      <body name="l1" pos="0 0 0.05">
        <joint name="j1" axis="0 1 0" range="-30 60"/>
        <body name="tip" pos="0 0 0.05"><geom type="sphere" size="0.012"/></body>
      </body>
      <body name="l2" pos="0 0.03 0.05">
        <joint name="j2" axis="0 1 0" {limits}/>
        <body name="tip2" pos="0 0 0.05"><geom type="capsule" fromto="0 0 0 0 0 0.02" size="0.008"/></body>
      </body>
    </body>
  </worldbody>{extra}
</mujoco>"""


def _hand(free: str = "", limits: str = 'range="0 90"', extra: str = "") -> str:
    return _HAND.format(free=free, limits=limits, extra=extra)


def test_a_small_mjcf_loads_with_degrees_radii_and_a_fixed_base() -> None:
    hand = load_hand(_hand())
    assert hand.joint_names == ("j1", "j2") and [f.name for f in hand.fingers] == ["tip", "tip2"]
    assert np.allclose(hand.lower, np.radians([-30, 0])) and np.allclose(hand.upper, np.radians([60, 90]))
    assert [f.tip_radius for f in hand.fingers] == [0.012, 0.008]
    assert np.allclose(hand.contact_points(np.zeros(2))["tip"], [0, 0, 0.1])


def test_a_floating_base_is_refused_like_the_urdfs_and_locks() -> None:
    text = _hand(free='<freejoint name="float"/>')
    with pytest.raises(HandModelError, match=r"floating or moving base.*lock=\['float'\]"):
        load_hand(text)
    assert load_hand(text, lock=["float"]).joint_names == ("j1", "j2")


#: l2 (and its joint) inside a <frame>: Pinocchio 4.1 parses the hand without them.
_FRAMED = (
    _hand()
    .replace('<body name="l2"', '<frame pos="0 0 0.01"><body name="l2"')
    .replace("</body>\n    </body>", "</body></frame>\n    </body>")
)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        (_hand(limits=""), "joint 'j2' has no finite limits"),
        (_hand(extra='<equality><joint joint1="j1" joint2="j2"/></equality>'), r"<equality><joint> \('j1' -> 'j2'\)"),
        (_hand(extra='<include file="other.xml"/>'), "does not read <include>"),
        (_hand().replace('name="l2"', 'name="l1"'), "two body elements are named 'l1'"),
        (_hand().replace('name="j2"', 'name="j1"'), "two joint elements are named 'j1'"),
        (_hand().replace('<joint name="j2"', '<joint name="j2" type="weird"'), "parse the MJCF: Unknown joint type"),
        (_hand().replace('<body name="palm">', '<body name="palm" childclass="no">'), "cannot parse the MJCF"),
        (_hand().replace("</mujoco>", ""), "not well-formed XML"),
        (_FRAMED, "<frame>"),
        (_hand().replace('name="l2" ', ""), "body number 4 .* has no name"),
        (_hand().replace('<joint name="j2" ', "<joint "), "joint number 2 .* has no name"),
        (_hand().replace('axis="0 1 0" range="0', 'axis="0 0 0" range="0'), "axis='0 0 0': expected a direction"),
        (
            _hand().replace('name="tip" pos="0 0 0.05"', 'name="tip" pos="nan 0 0.05"'),
            "pos='nan 0 0.05': expected 3 finite numbers",
        ),
        (_hand().replace('range="0 90"', 'range="0"'), "range='0': expected 2 finite numbers"),
        (_hand().replace('<body name="l1"', '<body name="l1" quat="0 0 0 0"'), "quat='0 0 0 0': expected a direction"),
        ('<mujoco><compiler autolimits="false"/><worldbody/></mujoco>', "autolimits"),
        ('<mujoco><compiler eulerseq="zyx"/><worldbody/></mujoco>', "eulerseq"),
        ("<mujoco><worldbody>" + '<body name="b"/>' * 600 + "</worldbody></mujoco>", "600 bodies"),
    ],
)
def test_what_pinocchios_mjcf_parser_cannot_read_gets_a_named_error(text: str, match: str) -> None:
    with pytest.raises(HandModelError, match=match):
        load_hand(text)


def test_is_mjcf_looks_at_the_first_element() -> None:
    assert is_mjcf('<?xml version="1.0"?>\n<!-- a hand -->\n<mujoco model="x"/>')
    assert not is_mjcf('<?xml version="1.0"?><robot name="mujoco"/>')
    assert not is_mjcf("<!-- unterminated") and not is_mjcf("<mujocoX/>")
