"""The hand-level grasp equilibrium, ``graspopt.equilibrium(hand, q, material)``.

Checked against an independent path: contact frames from Pinocchio's own placements (contact
point from ``oMf``, distal direction from the last joint's ``oMi``, its axis from Pinocchio's
joint Jacobian) and a plain per-line loop over the 16 lines of model.md; plus the classic
antipodal test at r = 0, invariances (rigid motion of the whole hand, mirror images), the
monotonicity in μ, a three-finger hand, and the documented errors.
"""

from __future__ import annotations

import itertools
import math
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import graspopt
from graspopt import (
    FrameNotFound,
    HandParameters,
    InvalidInput,
    Material,
    Sphere,
    UnknownMaterial,
    equilibrium,
    hand_urdf,
    initial_grasp,
    load_hand,
    resolve_contact,
)
from graspopt.model.hand import Hand

from helpers import MATERIALS

SETTINGS = settings(derandomize=True, max_examples=40, deadline=None)
CORNERS = ((-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0))  # (s1, s2) on (t1, t2), model.md
TOL = 1e-12  # [rad], [m]: two float paths through ~10 operations on cm-sized numbers


# -- fixtures ----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def start(hand: Hand) -> np.ndarray:
    """The paper's start: 70 mm sphere, distal phalanges parallel, COM between the tips."""
    return initial_grasp(hand, Sphere()).q


@pytest.fixture(scope="module")
def near_start(hand: Hand, start: np.ndarray) -> np.ndarray:
    """60 seeded configurations within ±0.25 rad of the start: some hold, some fail."""
    rng = np.random.default_rng(20261214)
    return start + rng.uniform(-0.25, 0.25, size=(60, hand.nq))


def rigid(mu: float, r: float) -> Material:
    return Material(name="test-fixed", friction_coefficient=mu, clearance_radius=r)


# -- the independent path --------------------------------------------------------------------
def pinocchio_frames(hand: Hand, q: np.ndarray) -> dict[str, tuple[np.ndarray, ...]]:
    """Finger -> (c, n, t1, t2) from Pinocchio placements alone, world frame."""
    model = hand.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    pin.computeJointJacobians(model, data, q)
    out = {}
    for f in hand.fingers:
        j = f.joint_ids[-1]
        c = np.array(data.oMf[f.contact_frame_id].translation)
        d = c - data.oMi[j].translation
        d /= np.linalg.norm(d)
        jac = pin.getJointJacobian(model, data, j, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        axis = jac[3:, model.joints[j].idx_v]  # the joint's angular velocity per rad/s, in W
        n = np.cross(axis, d)
        n /= np.linalg.norm(n)
        out[f.name] = (c, n, d, np.cross(n, d))
    return out


def angle_to_axis(u: np.ndarray, n: np.ndarray) -> float:
    """Angle between the line along u and the double-sided axis n [rad], in [0, π/2]."""
    return math.atan2(float(np.linalg.norm(np.cross(u, n))), abs(float(u @ n)))


def reference(fa: tuple[np.ndarray, ...], fb: tuple[np.ndarray, ...], mu: float, r: float) -> dict:
    """The 16-line test of model.md, one line at a time."""
    lam = math.atan(mu)
    (ca, na, t1a, t2a), (cb, nb, t1b, t2b) = fa, fb
    pa = [ca + r * (s1 * t1a + s2 * t2a) for s1, s2 in CORNERS]
    pb = [cb + r * (s1 * t1b + s2 * t2b) for s1, s2 in CORNERS]
    holding, margins = [], []
    for i, j in itertools.product(range(4), range(4)):
        u = pb[j] - pa[i]
        u = u / np.linalg.norm(u)
        aa, ab = angle_to_axis(u, na), angle_to_axis(u, nb)
        holding.append(aa <= lam and ab <= lam)
        margins.append(lam - max(aa, ab))
    return {
        "holding": np.array(holding),
        "holds": any(holding),
        "margin": max(margins),
        "points_a": np.array(pa),
        "points_b": np.array(pb),
    }


def classic_antipodal(fa: tuple[np.ndarray, ...], fb: tuple[np.ndarray, ...], mu: float) -> tuple[bool, float]:
    """Two point contacts with friction: the line between the contacts in both cones."""
    lam = math.atan(mu)
    u = fb[0] - fa[0]
    u = u / np.linalg.norm(u)
    aa = math.acos(min(1.0, abs(float(u @ fa[1]))))
    ab = math.acos(min(1.0, abs(float(u @ fb[1]))))
    return (aa <= lam and ab <= lam), lam - max(aa, ab)


# -- the paper's start -----------------------------------------------------------------------
@pytest.mark.parametrize("name", MATERIALS)
def test_start_holds_with_margin_lambda(hand: Hand, start: np.ndarray, name: str) -> None:
    """At the start the pads face each other along x: the best line is c_A -> c_B, margin λ."""
    res = equilibrium(hand, start, name)
    contact = resolve_contact(name)
    assert res.fingers == ("A", "B")
    assert res.contact == contact
    assert res.holds is True and isinstance(res.margin, float)  # Python scalars for one q
    lam = math.atan(contact.friction_coefficient)
    assert float(res.margin) == pytest.approx(lam, abs=1e-12)
    ref = reference(
        *(pinocchio_frames(hand, start)[f] for f in "AB"), contact.friction_coefficient, contact.clearance_radius
    )
    assert float(res.margin) == pytest.approx(ref["margin"], abs=TOL)
    np.testing.assert_array_equal(res.pair.holding, ref["holding"])
    np.testing.assert_allclose(res.pair.points_a, ref["points_a"], rtol=0, atol=TOL)
    np.testing.assert_allclose(res.pair.points_b, ref["points_b"], rtol=0, atol=TOL)
    # the start's geometry, independently: contacts 70 mm apart along x, normals ±x
    (ca, na, *_), (cb, nb, *_) = (pinocchio_frames(hand, start)[f] for f in "AB")
    np.testing.assert_allclose(cb - ca, [0.070, 0, 0], atol=1e-9)
    np.testing.assert_allclose(na, [1, 0, 0], atol=1e-9)
    np.testing.assert_allclose(nb, [-1, 0, 0], atol=1e-9)
    summary = res.as_json()
    assert summary["material"] == name and summary["holds"] is True


@pytest.mark.parametrize("name", MATERIALS)
def test_matches_pinocchio_reference_near_start(hand: Hand, near_start: np.ndarray, name: str) -> None:
    contact = resolve_contact(name)
    res = equilibrium(hand, near_start, name)
    holds = []
    for k, q in enumerate(near_start):
        ref = reference(
            *(pinocchio_frames(hand, q)[f] for f in "AB"), contact.friction_coefficient, contact.clearance_radius
        )
        holds.append(ref["holds"])
        assert bool(res.holds[k]) == ref["holds"], k
        assert float(res.margin[k]) == pytest.approx(ref["margin"], abs=TOL), k
        np.testing.assert_array_equal(res.pair.holding[k], ref["holding"])
        np.testing.assert_allclose(res.pair.points_a[k], ref["points_a"], rtol=0, atol=TOL)
    assert 0 < sum(holds) < len(holds), "the sample must contain holding and failing grasps"


def test_batch_equals_per_configuration(hand: Hand, near_start: np.ndarray) -> None:
    """A batch (numpy chain walk) against one call per q (one Pinocchio pass): to round-off."""
    batch = equilibrium(hand, near_start, "ecoflex-00-50")
    assert batch.holds.shape == batch.margin.shape == (len(near_start),)
    for k, q in enumerate(near_start):
        one = equilibrium(hand, q, "ecoflex-00-50")
        assert isinstance(one.holds, bool) and isinstance(one.margin, float)
        assert bool(one.holds) == bool(batch.holds[k])
        assert float(one.margin) == pytest.approx(float(batch.margin[k]), abs=1e-15)
        assert int(one.pair.best_line) == int(batch.pair.best_line[k])
        np.testing.assert_array_equal(one.pair.holding, batch.pair.holding[k])
        np.testing.assert_allclose(one.pair.points_b, batch.pair.points_b[k], rtol=0, atol=1e-16)
        np.testing.assert_allclose(one.pair.normal_a, batch.pair.normal_a[k], rtol=0, atol=1e-15)


# -- r = 0: the classic antipodal test -------------------------------------------------------
@pytest.mark.parametrize("mu", [0.3, 0.537, 1.2])
def test_zero_clearance_is_the_classic_antipodal_test(hand: Hand, near_start: np.ndarray, mu: float) -> None:
    res = equilibrium(hand, near_start, rigid(mu, 0.0))
    assert res.contact.clearance_radius == 0.0
    # all 16 lines are the one line c_A -> c_B
    assert np.all(res.pair.holding == res.pair.holding[:, :1])
    outcomes = []
    for k, q in enumerate(near_start):
        fa, fb = (pinocchio_frames(hand, q)[f] for f in "AB")
        u = fb[0] - fa[0]
        # near the start the pads face each other, so one- and double-sided cones agree here
        assert u @ fa[1] > 0 > u @ fb[1]
        holds, margin = classic_antipodal(fa, fb, mu)
        outcomes.append(holds)
        assert bool(res.holds[k]) == holds, k
        assert float(res.margin[k]) == pytest.approx(margin, abs=1e-9), k  # acos: ~1e-9 near 0
    assert 0 < sum(outcomes) < len(outcomes)


# -- invariances -----------------------------------------------------------------------------
def random_transform(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    rpy = rng.uniform(-math.pi, math.pi, 3)
    xyz = rng.uniform(-0.5, 0.5, 3)
    return rpy, xyz


def wrapped_hand(rpy: np.ndarray, xyz: np.ndarray) -> Hand:
    """The prototype with its palm placed at (xyz, rpy) in a new world link by a fixed joint."""
    root = ET.fromstring(hand_urdf().encode())
    ET.SubElement(root, "link", name="new_world")
    joint = ET.SubElement(root, "joint", name="new_world_to_palm", type="fixed")
    ET.SubElement(joint, "parent", link="new_world")
    ET.SubElement(joint, "child", link="palm")
    ET.SubElement(joint, "origin", xyz=" ".join(map(repr, xyz.tolist())), rpy=" ".join(map(repr, rpy.tolist())))
    return load_hand(ET.tostring(root, encoding="unicode"))


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_moving_the_whole_hand_changes_nothing(hand: Hand, near_start: np.ndarray, seed: int) -> None:
    rpy, xyz = random_transform(np.random.default_rng(seed))
    moved = wrapped_hand(rpy, xyz)
    assert moved.joint_names == hand.joint_names
    # the transform, independently: URDF rpy is R = Rz(yaw) Ry(pitch) Rx(roll)
    (cr, cp, cy), (sr, sp, sy) = np.cos(rpy), np.sin(rpy)
    rot = (
        np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
        @ np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
        @ np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    )
    palm = moved.frame_placement("palm", near_start[0])
    np.testing.assert_allclose(palm.rotation, rot, atol=1e-12)
    np.testing.assert_allclose(palm.translation, xyz, atol=1e-12)
    # the object moves with the hand: equilibrium sees it only through the contacts
    for name in ("dragon-skin-30", "ecoflex-00-30"):
        a, b = equilibrium(hand, near_start, name), equilibrium(moved, near_start, name)
        np.testing.assert_array_equal(a.holds, b.holds)
        np.testing.assert_allclose(b.margin, a.margin, rtol=0, atol=TOL)
        np.testing.assert_array_equal(a.pair.holding, b.pair.holding)
        np.testing.assert_allclose(b.pair.points_a, a.pair.points_a @ rot.T + xyz, rtol=0, atol=TOL)
        np.testing.assert_allclose(b.pair.normal_b, a.pair.normal_b @ rot.T, rtol=0, atol=TOL)


#: Line k = 4 i + j of a mirror image is line 4 (i ^ 1) + (j ^ 1): a reflection keeps n and t1
#: mirrored but t2 = n × t1 becomes minus its mirror image, so corner (s1, s2) -> (s1, -s2).
MIRRORED_LINE = np.array([4 * (i ^ 1) + (j ^ 1) for i in range(4) for j in range(4)])


def test_mirror_through_the_finger_plane(hand: Hand, near_start: np.ndarray) -> None:
    """Reflection y -> -y (the prototype's plane of symmetry XZ): θ1 of both fingers negated."""
    mirror = np.diag([1.0, -1.0, 1.0])
    q = near_start.copy()
    q[:, [0, 4]] *= -1.0
    a, b = equilibrium(hand, near_start, "ecoflex-00-50"), equilibrium(hand, q, "ecoflex-00-50")
    np.testing.assert_array_equal(a.holds, b.holds)
    np.testing.assert_allclose(b.margin, a.margin, rtol=0, atol=TOL)
    np.testing.assert_allclose(b.pair.points_a, a.pair.points_a[:, [1, 0, 3, 2]] @ mirror, rtol=0, atol=TOL)
    np.testing.assert_array_equal(b.pair.holding, a.pair.holding[:, MIRRORED_LINE])


def test_swapping_fingers_a_and_b_mirrors_the_result(hand: Hand, near_start: np.ndarray) -> None:
    """Reflection x -> -x maps finger A at (θ1, θ2, θ3, θ4) onto finger B at (−θ1, θ2, θ3, θ4)."""
    mirror = np.diag([-1.0, 1.0, 1.0])
    q = near_start[:, [4, 5, 6, 7, 0, 1, 2, 3]].copy()
    q[:, [0, 4]] *= -1.0
    a = equilibrium(hand, near_start, "dragon-skin-30")
    b = equilibrium(hand, q, "dragon-skin-30", fingers=("B", "A"))  # B now plays A's part
    assert b.fingers == ("B", "A")
    np.testing.assert_array_equal(a.holds, b.holds)
    np.testing.assert_allclose(b.margin, a.margin, rtol=0, atol=TOL)
    np.testing.assert_allclose(b.pair.points_a, a.pair.points_a[:, [1, 0, 3, 2]] @ mirror, rtol=0, atol=TOL)
    np.testing.assert_allclose(b.pair.normal_b, a.pair.normal_b @ mirror, rtol=0, atol=TOL)
    np.testing.assert_array_equal(b.pair.holding, a.pair.holding[:, MIRRORED_LINE])


def test_finger_order_transposes_the_lines(hand: Hand, near_start: np.ndarray) -> None:
    ab = equilibrium(hand, near_start, "ecoflex-00-30")
    ba = equilibrium(hand, near_start, "ecoflex-00-30", fingers=["B", "A"])
    np.testing.assert_array_equal(ab.holds, ba.holds)
    np.testing.assert_allclose(ba.margin, ab.margin, rtol=0, atol=TOL)
    transposed = np.array([4 * j + i for i in range(4) for j in range(4)])
    np.testing.assert_array_equal(ba.pair.holding, ab.pair.holding[:, transposed])


# -- monotone in μ ---------------------------------------------------------------------------
@SETTINGS
@given(
    delta=st.lists(st.floats(-0.3, 0.3), min_size=8, max_size=8),
    mu=st.floats(0.05, 2.0),
    factor=st.floats(1.0, 5.0),
    r=st.sampled_from([0.0, 0.002, 0.005]),
)
def test_larger_friction_never_breaks_a_holding_grasp(
    hand: Hand, start: np.ndarray, delta: list[float], mu: float, factor: float, r: float
) -> None:
    q = start + np.array(delta)
    low, high = equilibrium(hand, q, rigid(mu, r)), equilibrium(hand, q, rigid(mu * factor, r))
    if low.holds:
        assert high.holds
    assert high.margin >= low.margin
    # the best line does not depend on μ: the margin grows by exactly Δλ
    assert float(high.margin - low.margin) == pytest.approx(math.atan(mu * factor) - math.atan(mu), abs=1e-12)


# -- three fingers ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def hand3() -> Hand:
    return load_hand(HandParameters(n_fingers=3))


def symmetric_q3(hand3: Hand, start: np.ndarray) -> np.ndarray:
    """Every finger as the prototype's finger A at the start: pads horizontal, facing the centre."""
    return np.tile(start[:4], 3)


@pytest.mark.parametrize("name", MATERIALS)
def test_three_fingers_symmetric_pairs_at_thirty_degrees(hand3: Hand, start: np.ndarray, name: str) -> None:
    """Tips at 120° around the palm, pads at the centre: each chord makes 30° with both pads."""
    res = equilibrium(hand3, symmetric_q3(hand3, start), name)
    lam = resolve_contact(name).friction_angle
    assert res.fingers == ("A", "B", "C")
    assert res.pairwise is not None
    assert res.pairwise.pairs == (("A", "B"), ("A", "C"), ("B", "C"))
    np.testing.assert_allclose(res.pairwise.margin, lam - math.pi / 6, atol=1e-12)
    # every pair alone needs 30° (Dragon Skin 30, λ ≈ 28.2°, fails in pairs), but the three
    # squeeze together with forces near the pad normals: the n-finger model holds for all
    assert res.wrench is not None and res.wrench.method == "milp"
    assert bool(res.holds)
    assert float(res.margin) > max(0.0, float(res.pairwise.margin.max()))


def test_three_fingers_are_pairwise_two_finger_tests(hand3: Hand, start: np.ndarray) -> None:
    rng = np.random.default_rng(7)
    Q = symmetric_q3(hand3, start) + rng.uniform(-0.2, 0.2, size=(12, hand3.nq))
    contact = resolve_contact("ecoflex-00-50")
    res = equilibrium(hand3, Q, contact)
    assert res.pairwise is not None
    for p, (a, b) in enumerate(res.pairwise.pairs):
        two = equilibrium(hand3, Q, contact, fingers=(a, b))
        np.testing.assert_array_equal(res.pairwise.holds[:, p], two.holds)
        np.testing.assert_allclose(res.pairwise.margin[:, p], two.margin, rtol=0, atol=0)
        for k in (0, 11):  # and against the Pinocchio path
            fr = pinocchio_frames(hand3, Q[k])
            ref = reference(fr[a], fr[b], contact.friction_coefficient, contact.clearance_radius)
            assert float(two.margin[k]) == pytest.approx(ref["margin"], abs=TOL)
    # the n-finger verdict contains every pair's squeeze (the third fingertip idle)
    np.testing.assert_array_equal(res.holds, res.margin >= 0)
    assert np.all(res.margin >= res.pairwise.margin.max(axis=1) - 1e-12)
    assert 0 < int(res.pairwise.holds.sum()) < res.pairwise.holds.size


# -- bad input -------------------------------------------------------------------------------
def test_non_positive_friction_is_refused(hand: Hand, start: np.ndarray) -> None:
    for mu in (0.0, -0.5, math.nan):
        with pytest.raises(InvalidInput, match=r"friction_coefficient: expected"):
            equilibrium(hand, start, Material(name="bad-mu", friction_coefficient=mu, clearance_radius=0.001))
    with pytest.raises(InvalidInput, match=r"friction_coefficient: expected a value > 0"):
        equilibrium(hand, start, resolve_contact("dragon-skin-30", friction_coefficient=0.0))


def test_negative_clearance_is_refused(hand: Hand, start: np.ndarray) -> None:
    with pytest.raises(InvalidInput, match=r"clearance_radius: expected a value >= 0 m, got -0.001"):
        equilibrium(hand, start, Material(name="bad-r", friction_coefficient=0.5, clearance_radius=-0.001))
    with pytest.raises(InvalidInput, match=r"clearance_radius: expected a value >= 0"):
        equilibrium(hand, start, resolve_contact("ecoflex-00-30", clearance_radius=-1e-4))


def test_bad_configurations_are_refused(hand: Hand, start: np.ndarray) -> None:
    with pytest.raises(InvalidInput, match=r"q: expected shape \(8,\) or \(N, 8\).*got \(7,\)"):
        equilibrium(hand, start[:7], "dragon-skin-30")
    with pytest.raises(InvalidInput, match=r"q: expected shape .*got \(3, 9\)"):
        equilibrium(hand, np.zeros((3, 9)), "dragon-skin-30")
    q = start.copy()
    q[5] = math.nan
    with pytest.raises(InvalidInput, match=r"q: expected finite values, got nan at index \(5,\)"):
        equilibrium(hand, q, "dragon-skin-30")
    Q = np.tile(start, (4, 1))
    Q[2, 1] = math.inf
    with pytest.raises(InvalidInput, match=r"q: expected finite values, got inf at index \(2, 1\)"):
        equilibrium(hand, Q, "dragon-skin-30")


def test_bad_fingers_and_materials_are_refused(hand: Hand, start: np.ndarray) -> None:
    with pytest.raises(InvalidInput, match=r"at least two grasping fingers, got \['A'\]"):
        equilibrium(hand, start, "dragon-skin-30", fingers=("A",))
    with pytest.raises(InvalidInput, match=r"two distinct fingers, got \['A', 'A'\]"):
        equilibrium(hand, start, "dragon-skin-30", fingers=("A", "A"))
    with pytest.raises(FrameNotFound, match=r"finger 'C' not found; available: A, B"):
        equilibrium(hand, start, "dragon-skin-30", fingers=("A", "C"))
    with pytest.raises(UnknownMaterial, match=r"known materials: .*dragon-skin-30"):
        equilibrium(hand, start, "unobtainium")


def test_errors_derive_from_the_base_class(hand: Hand, start: np.ndarray) -> None:
    with pytest.raises(graspopt.GraspoptError):
        equilibrium(hand, start[:3], "dragon-skin-30")
