"""``equilibrium(hand, q)`` for two fingers: FK and the 16 lines in one compiled pass (contact.pair_fk).

Against an independent path on seeded random configurations and edge cases: the contact
frames from Pinocchio's placements (contact point ``oMf``, distal direction from the last
joint's ``oMi``, pad normal ``s (R a) × d``) and the array-level 16-line test
:func:`graspopt.contact.cones.pair_equilibrium` — verdicts identical, margins to 1e-12 rad.
Plus: one configuration is its batch row bit for bit, the lazy fields of a batch are those of
the array-level test on the kernel's frames, errors are those of the full checks, threads.
"""

from __future__ import annotations

import threading

import numpy as np
import pinocchio as pin
import pytest

import graspopt as go
from graspopt.contact import cones, pair_fk
from graspopt.contact.fingertips import contact_frames
from graspopt.contact.frames import ContactFrame
from graspopt.errors import InvalidInput
from graspopt.model.generator import HandParameters
from graspopt.model.structure import joint_axis

from helpers import REPO, run_threads

TOL = 1e-12  # [rad]
DEXMATE = REPO / "tests" / "data" / "dexmate_f5d6" / "f5d6_right.urdf"


def _hands() -> dict[str, tuple[go.Hand, tuple[str, str]]]:
    allegro = go.load_hand("allegro-right")
    thumb, index = allegro.fingers[-1].name, allegro.fingers[0].name
    dex = go.load_hand(DEXMATE)
    return {
        "prototype": (go.load_hand("prototype"), ("A", "B")),
        "allegro-right": (allegro, (thumb, index)),
        "allegro-left": (go.load_hand("allegro-left"), (thumb, index)),
        "dexmate-f5d6 (mimic)": (dex, ("R_th_tip", "R_mf_tip")),
        "generated (mimic, 3 fingers)": (go.load_hand(HandParameters(n_fingers=3, mimic_distal=-0.8)), ("A", "C")),
    }


@pytest.fixture(scope="module")
def hands() -> dict[str, tuple[go.Hand, tuple[str, str]]]:
    return _hands()


def pinocchio_pair(hand: go.Hand, q: np.ndarray, fingers: tuple[str, str], mu: float, r: float):  # noqa: ANN201
    """The independent path: Pinocchio's placements, then the array-level 16-line test."""
    data = hand.model.createData()
    pin.framesForwardKinematics(hand.model, data, q)
    frames = []
    for name in fingers:
        f = hand.finger(name)
        j = f.distal_joint  # the last joint, a mimic joint on some hands
        c = np.array(data.oMf[f.contact_frame_id].translation)
        d = c - data.oMi[j].translation
        d /= np.linalg.norm(d)
        n = f.closing_sign * np.cross(data.oMi[j].rotation @ joint_axis(hand.model, j), d)
        frames.append(ContactFrame(c, n / np.linalg.norm(n), d))
    return cones.pair_equilibrium(*frames, mu, r)


def _configurations(hand: go.Hand, n: int, seed: int) -> np.ndarray:
    """Seeded configurations: uniform in the limits, then the edge cases (all at a limit, straight)."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(hand.lower, hand.upper, (n, hand.nq))
    q[0], q[1] = hand.lower, hand.upper  # every joint at a limit
    q[2] = np.clip(0.0, hand.lower, hand.upper)  # straight fingers (where 0 is inside the limits)
    return q


@pytest.mark.parametrize("material", ["dragon-skin-30", "ecoflex-00-30"])
def test_one_configuration_and_the_batch_match_pinocchio(hands, material: str) -> None:
    contact = go.resolve_contact(material)
    mu, r = contact.friction_coefficient, contact.clearance_radius
    seen = set()
    for name, (hand, fingers) in hands.items():
        Q = _configurations(hand, 40, seed=len(name))
        if name == "prototype":  # the paper's start: mirror-symmetric, tied lines
            Q[3] = go.initial_grasp(hand, go.Sphere()).q
        batch = go.equilibrium(hand, Q, material, fingers=fingers)
        for k, q in enumerate(Q):
            one = go.equilibrium(hand, q, material, fingers=fingers)
            ref = pinocchio_pair(hand, q, fingers, mu, r)
            where = f"{name} q #{k}"
            assert one.holds is bool(ref.holds) and bool(batch.holds[k]) == one.holds, where
            assert abs(one.margin - float(ref.margin)) <= TOL, where
            assert one.margin == float(batch.margin[k]), where
            np.testing.assert_array_equal(one.pair.holding, ref.holding, err_msg=where)
            np.testing.assert_allclose(one.pair.points_a, ref.points_a, rtol=0, atol=TOL, err_msg=where)
            np.testing.assert_allclose(one.pair.normal_b, ref.normal_b, rtol=0, atol=TOL, err_msg=where)
            seen.add(one.holds)
    assert seen == {True, False}  # both verdicts are exercised


def test_one_configuration_is_its_batch_row_bit_for_bit(hands) -> None:
    hand, fingers = hands["allegro-right"]
    Q = _configurations(hand, 25, seed=3)
    batch = go.equilibrium(hand, Q, "ecoflex-00-50", fingers=fingers)
    for k, q in enumerate(Q):
        one = go.equilibrium(hand, q, "ecoflex-00-50", fingers=list(fingers))
        row = batch.pair.select(k)
        for field in ("points_a", "points_b", "normal_a", "normal_b", "in_cone_a", "in_cone_b", "holding"):
            a, b = getattr(one.pair, field), getattr(row, field)
            assert a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b), field
            assert not a.flags.writeable, field
        assert (one.pair.margin.shape, one.pair.holds.dtype, one.pair.best_line.dtype) == ((), bool, np.intp)
        assert float(one.pair.margin) == one.margin and int(one.pair.best_line) == int(row.best_line)


def test_the_lazy_fields_of_a_batch_are_the_array_level_test(hands) -> None:
    """The batch's points, normals and flags (computed on first read) = pair_equilibrium on contact_frames."""
    hand, fingers = hands["prototype"]
    Q = _configurations(hand, 300, seed=5)
    res = go.equilibrium(hand, Q, "dragon-skin-30")
    Q[:] = 0.0  # the caller's array changes after the call: the result does not
    frames = contact_frames(hand, _configurations(hand, 300, seed=5))
    c = go.resolve_contact("dragon-skin-30")
    ref = cones.pair_equilibrium(frames["A"], frames["B"], c.friction_coefficient, c.clearance_radius)
    for field in ("margin", "holds", "best_line", "friction_angle", "points_a", "holding", "normal_a", "in_cone_b"):
        a, b = getattr(res.pair, field), getattr(ref, field)
        assert a.shape == b.shape and a.dtype == b.dtype and np.array_equal(a, b), field
        assert not a.flags.writeable, field
    assert np.array_equal(res.pair.select(7).points_b, ref.points_b[7])


def test_a_non_finite_or_misshapen_q_is_named_as_by_the_full_checks(hands) -> None:
    hand, _ = hands["prototype"]
    q = go.initial_grasp(hand, go.Sphere()).q.copy()
    q[5] = np.nan
    with pytest.raises(InvalidInput, match=r"q: expected finite values, got nan at index \(5,\)"):
        go.equilibrium(hand, q, "dragon-skin-30")
    Q = np.tile(go.initial_grasp(hand, go.Sphere()).q, (4, 1))
    Q[2, 1] = np.inf
    with pytest.raises(InvalidInput, match=r"got inf at index \(2, 1\)"):
        go.equilibrium(hand, Q, "dragon-skin-30")
    with pytest.raises(InvalidInput, match=r"q: expected shape \(8,\) or \(N, 8\)"):
        go.equilibrium(hand, np.zeros(7), "dragon-skin-30")
    as_ints = np.zeros(8, dtype=int)  # another dtype: the full path converts it
    assert (
        go.equilibrium(hand, as_ints, "dragon-skin-30").margin
        == go.equilibrium(hand, np.zeros(8), "dragon-skin-30").margin
    )
    strided = np.zeros((8, 2))[:, 0]  # any layout
    assert (
        go.equilibrium(hand, strided, "dragon-skin-30").margin
        == go.equilibrium(hand, np.zeros(8), "dragon-skin-30").margin
    )


def test_wrong_arguments_raise_every_time_and_are_not_kept(hands) -> None:
    hand, _ = hands["prototype"]
    q = go.initial_grasp(hand, go.Sphere()).q
    for _ in range(2):
        with pytest.raises(InvalidInput, match="two distinct fingers"):
            go.equilibrium(hand, q, "dragon-skin-30", fingers=("A", "A"))
        with pytest.raises(go.UnknownMaterial):
            go.equilibrium(hand, q, "no-such-material")
        with pytest.raises(InvalidInput):
            go.equilibrium(hand, q, "dragon-skin-30", fingers="AB")
    contact = go.resolve_contact("dragon-skin-30")
    assert go.equilibrium(hand, q, contact).contact is contact  # the caller's own contact object


def test_the_cache_of_prepared_arguments_is_bounded(hands) -> None:
    hand, _ = hands["prototype"]
    q = go.initial_grasp(hand, go.Sphere()).q
    for _ in range(3 * pair_fk._KEEP):  # a new contact object each call
        go.equilibrium(hand, q, go.resolve_contact("dragon-skin-30"))
    assert len(pair_fk._CACHE[id(hand)][1]) <= pair_fk._KEEP
    gone = go.load_hand("prototype")
    go.equilibrium(gone, q, "dragon-skin-30")
    hid = id(gone)
    assert pair_fk._CACHE[hid][0]() is gone
    del gone
    assert hid not in pair_fk._CACHE  # an entry goes with its hand


def test_a_hand_freed_while_the_cache_is_locked_does_not_deadlock(hands) -> None:
    """The weak reference's callback takes the cache's lock; a hand can die inside keep()
    (the cyclic collector runs at any allocation), so the lock must be re-entrant."""
    hand, _ = hands["prototype"]
    q = go.initial_grasp(hand, go.Sphere()).q
    box = [go.load_hand("prototype")]
    go.equilibrium(box[0], q, "dragon-skin-30")
    hid = id(box[0])

    def free_under_the_lock() -> None:
        with pair_fk._LOCK:
            box.clear()  # the last reference: the callback runs here, in this thread

    worker = threading.Thread(target=free_under_the_lock, daemon=True)
    worker.start()
    worker.join(timeout=10.0)
    assert not worker.is_alive(), "the cache's weak-reference callback deadlocked on its own lock"
    assert hid not in pair_fk._CACHE


def test_a_short_line_is_named_as_by_the_array_level_test(monkeypatch: pytest.MonkeyPatch, hands) -> None:
    """Every line shorter than 1 m (the bound raised for the test): the error of pair_equilibrium on the same frames."""
    hand, _ = hands["prototype"]
    q = go.initial_grasp(hand, go.Sphere()).q
    Q = np.stack([q, q + 0.01])
    frames = contact_frames(hand, Q)
    monkeypatch.setattr(pair_fk, "_SHORTEST", 1.0)
    monkeypatch.setattr(cones, "MIN_LINE_LENGTH", 1.0)
    c = go.resolve_contact("ecoflex-00-30")
    with pytest.raises(InvalidInput) as want:
        cones.pair_equilibrium(frames["A"], frames["B"], c.friction_coefficient, c.clearance_radius)
    with pytest.raises(InvalidInput) as got:
        go.equilibrium(hand, Q, c)
    assert str(got.value) == str(want.value) and "batch index (0,), line 0" in str(got.value)
    with pytest.raises(InvalidInput, match=r"at batch index \(\), line 0$"):
        go.equilibrium(hand, q, c)


def test_threads_share_one_hand(hands) -> None:
    hand, fingers = hands["allegro-right"]
    Q = _configurations(hand, 64, seed=9)
    want_batch = go.equilibrium(hand, Q, "dragon-skin-30", fingers=fingers).margin
    want = [go.equilibrium(hand, q, "dragon-skin-30", fingers=fingers).margin for q in Q]
    bad = []

    def work(t: int) -> None:
        for _ in range(3):
            if not np.array_equal(go.equilibrium(hand, Q, "dragon-skin-30", fingers=fingers).margin, want_batch):
                bad.append(("batch", t))
            for k in range(t, len(Q), 4):
                if go.equilibrium(hand, Q[k], "dragon-skin-30", fingers=fingers).margin != want[k]:
                    bad.append((k, t))

    run_threads(work, 4)
    assert bad == []


def test_a_single_result_keeps_its_configuration_and_prints_copies_as_grasp_equilibrium(hands) -> None:
    """The pair of a single call is made on first read, from the configuration of the call."""
    import copy

    hand, fingers = hands["allegro-right"]
    q = _configurations(hand, 8, seed=21)[5].copy()
    want = go.equilibrium(hand, q.copy(), "ecoflex-00-30", fingers=fingers)
    want_points = want.pair.points_a.copy()
    one = go.equilibrium(hand, q, "ecoflex-00-30", fingers=fingers)
    q[:] = hand.lower  # the caller's array changes before the pair is read
    assert np.array_equal(one.pair.points_a, want_points) and one.pair is one.pair
    assert float(one.pair.margin) == one.margin == want.margin and isinstance(one, go.GraspEquilibrium)
    assert repr(one).startswith("GraspEquilibrium(fingers=") and repr(one) == repr(want).replace(
        repr(want.pair), repr(one.pair)
    )
    back = copy.copy(go.equilibrium(hand, q, "ecoflex-00-30", fingers=fingers))
    assert type(back) is go.GraspEquilibrium and back.pairwise is None and back.wrench is None
    assert np.array_equal(back.pair.holding, go.equilibrium(hand, q, "ecoflex-00-30", fingers=fingers).pair.holding)
    assert back.as_json() == go.equilibrium(hand, q, "ecoflex-00-30", fingers=fingers).as_json()


def test_a_material_name_built_at_run_time_takes_the_kept_entry(monkeypatch: pytest.MonkeyPatch) -> None:
    """An equal name that is another str object (from "-".join, JSON, argv) finds the kept entry of
    the literal: no full check a call (before, its identity test sent every call the long way)."""
    import importlib

    module = importlib.import_module("graspopt.contact.equilibrium")
    hand = go.load_hand("prototype")
    start = go.initial_grasp(hand, go.Sphere(diameter=0.070))
    first = go.equilibrium(hand, start.q, "dragon-skin-30")  # kept now
    built = "-".join(["dragon", "skin", "30"])
    assert built == "dragon-skin-30" and built is not "dragon-skin-30"  # noqa: F632 - the point of the test
    full_checks = []
    original = module._arguments
    monkeypatch.setattr(module, "_arguments", lambda *a, **k: full_checks.append(1) or original(*a, **k))
    again = go.equilibrium(hand, start.q, built)
    assert full_checks == []
    assert again.margin == first.margin and again.holds == first.holds
