"""graspopt.solvers.closed_form (the closed form) against Pinocchio forward kinematics (issue 2 §4–§5).

The independent path is Pinocchio: joint values → ``framesForwardKinematics`` → (c, ω) →
closed form → joint values and FK again. Workspace distances are checked against the annulus
of wrist positions built from FK alone (the fully stretched and fully folded elbow), never
from the module's own reading of the model.
"""

from __future__ import annotations

import dataclasses
import importlib
import json
import math
import runpy
from functools import cache
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from graspopt.errors import InvalidInput, OutsideJointLimits, UnreachableTarget
from graspopt.model.generator import PROTOTYPE
from graspopt.model.hand import Finger, Hand, load_hand
from graspopt.solvers.closed_form import (
    ACOS_TOLERANCE,
    BRANCHES,
    ClosedFormBatch,
    ClosedFormResult,
    FingerSolution,
    closed_form,
    closed_form_batch,
)

REPO = Path(__file__).resolve().parents[2]
CASES = [
    ("prototype", "A"),
    ("prototype", "B"),
    ("allegro-right", "index"),
    ("allegro-right", "middle"),
    ("allegro-right", "ring"),
]
SETTINGS = settings(derandomize=True, max_examples=60, deadline=None)
Q_TOL = 1e-9  # rad, issue 2 §5
C_TOL = 1e-12  # m, issue 2 §5
W_TOL = 1e-12  # rad


@cache
def hand_of(source: str) -> Hand:
    return load_hand(source)


def wrap(a: float) -> float:
    return math.remainder(a, 2 * math.pi)


def fk(hand: Hand, finger: Finger, q: np.ndarray) -> tuple[np.ndarray, float, pin.Data]:
    """Contact point [m] and distal angle [rad] of ``finger`` at ``q``, from a fresh FK."""
    data = hand.model.createData()
    pin.framesForwardKinematics(hand.model, data, q)
    return data.oMf[finger.contact_frame_id].translation.copy(), hand.distal_angle(finger, q), data


def assert_reproduces(hand: Hand, sol: FingerSolution, q: np.ndarray, c: np.ndarray, omega: float) -> None:
    c2, omega2, _ = fk(hand, hand.finger(sol.finger), sol.apply(hand, q))
    assert np.max(np.abs(c2 - c)) <= C_TOL
    assert abs(wrap(omega2 - omega)) <= W_TOL


def finger_q(hand: Hand, finger: Finger, fractions: list[float], rng: np.random.Generator) -> np.ndarray:
    """A whole-hand q within limits: the finger's joints from ``fractions``, the rest random."""
    q = rng.uniform(hand.lower, hand.upper)
    idx = list(finger.q_indices)
    q[idx] = hand.lower[idx] + np.asarray(fractions) * (hand.upper[idx] - hand.lower[idx])
    return q


def yaw_distance(data: pin.Data, finger: Finger, c: np.ndarray) -> float:
    """Distance of a point from the finger's yaw axis (joint 1's z axis, as in both URDFs)."""
    M = data.oMi[finger.joint_ids[0]]
    d = c - M.translation
    return float(np.linalg.norm(d - (d @ M.rotation[:, 2]) * M.rotation[:, 2]))


# ---------------------------------------------------------------------------- round trips


@pytest.mark.parametrize(("source", "name"), CASES)
@SETTINGS
@given(fractions=st.lists(st.floats(0.0, 1.0), min_size=4, max_size=4), seed=st.integers(0, 2**16))
def test_round_trip(source: str, name: str, fractions: list[float], seed: int) -> None:
    hand = hand_of(source)
    finger = hand.finger(name)
    q = finger_q(hand, finger, fractions, np.random.default_rng(seed))
    theta3 = q[finger.q_indices[2]]
    c, omega, data = fk(hand, finger, q)
    # Conditioning, not tolerance: at a stretched elbow (θ3 = 0 on both hands) acos loses
    # half the digits, on the yaw axis θ1 is free. test_degenerate_targets covers both.
    assume(abs(math.sin(theta3)) > 1e-4 and yaw_distance(data, finger, c) > 1e-4)
    res = closed_form(hand, finger, c, omega, q_near=q)
    assert isinstance(res, ClosedFormResult)
    assert res.solution.joint_names == finger.joint_names and res.solution.finger == name
    assert np.max(np.abs(res.solution.q - q[list(finger.q_indices)])) <= Q_TOL
    assert res.solution.within_limits
    assert np.array_equal(res.point, c) and res.omega == omega
    assert any(b is res.solution for b in res.branches)
    labels = [(b.reach, b.elbow) for b in res.branches]
    assert labels == [br for br in BRANCHES if br in labels]  # distinct, in BRANCHES order
    for b in res.branches:
        assert_reproduces(hand, b, q, c, omega)
        inside = hand.within_limits(b.apply(hand, q))[list(finger.q_indices)]
        assert b.within_limits == bool(inside.all())


@pytest.mark.parametrize(("source", "name"), CASES)
def test_every_branch_reproduces_random_targets(source: str, name: str) -> None:
    """Without q_near; targets from random q, so often all four branches reach."""
    hand = hand_of(source)
    finger = hand.finger(name)
    rng = np.random.default_rng(11)
    counts = set()
    for _ in range(40):
        q = rng.uniform(hand.lower, hand.upper)
        c, omega, _ = fk(hand, finger, q)
        res = closed_form(hand, finger, c, omega, respect_limits=False)
        counts.add(len(res.branches))
        for b in res.branches:
            assert_reproduces(hand, b, q, c, omega)
            # Without q_near every angle is the representative nearest the middle of its range.
            mid = hand.neutral()[list(finger.q_indices)]
            assert np.all(np.abs(b.q - mid) <= math.pi + 1e-12)
    assert 4 in counts  # the test does see every branch


def test_degenerate_targets() -> None:
    """A stretched elbow and a contact on the yaw axis still put the contact on target."""
    hand = hand_of("prototype")
    finger = hand.finger("A")
    for qf in ([0.3, 0.4, 0.0, -0.2], [0.3, 0.0, 0.0, 0.0], [-0.5, 0.7, 1e-7, -0.3]):
        q = hand.neutral()
        q[:4] = qf
        c, omega, _ = fk(hand, finger, q)
        res = closed_form(hand, finger, c, omega, q_near=q)
        assert_reproduces(hand, res.solution, q, c, omega)
        if qf[1] != 0.0:  # θ1 is determined; the elbow only to sqrt(machine epsilon)
            assert np.max(np.abs(res.solution.q - q[:4])) < 1e-6


# ---------------------------------------------------------------------------- batch


def target_rows(hand: Hand, finger: Finger, n: int, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    """n targets: reachable within limits, reachable only outside the limits, unreachable."""
    qs = rng.uniform(hand.lower, hand.upper, size=(n, hand.nq))
    j1 = finger.q_indices[0]
    kind = rng.integers(0, 3, size=n)
    qs[kind == 1, j1] = hand.upper[j1] + 0.4  # θ1 and θ1 + π both beyond the limits
    C = np.empty((n, 3))
    W = np.empty(n)
    for i, q in enumerate(qs):
        C[i], W[i], _ = fk(hand, finger, q)
    far = kind == 2
    C[far] += rng.normal(size=(int(far.sum()), 3)) * 0.1
    return qs, C, W, kind


@pytest.mark.parametrize(("source", "name"), [CASES[0], CASES[2]])
@pytest.mark.parametrize("near", ["none", "shared", "rows"])
@pytest.mark.parametrize("respect_limits", [True, False])
def test_batch_agrees_with_scalar(source: str, name: str, near: str, respect_limits: bool) -> None:
    hand = hand_of(source)
    finger = hand.finger(name)
    rng = np.random.default_rng(5)
    qs, C, W, _ = target_rows(hand, finger, 120, rng)
    q_near = {"none": None, "shared": qs[0], "rows": qs}[near]
    batch = closed_form_batch(hand, finger, C, W, q_near=q_near, respect_limits=respect_limits, branches=True)
    assert isinstance(batch, ClosedFormBatch)
    assert batch.finger == name and batch.joint_names == finger.joint_names
    assert batch.q.shape == (120, 4) and batch.branch_q is not None and batch.branch_q.shape == (120, 4, 4)
    assert batch.branch_reachable.shape == batch.branch_valid.shape == (120, 4)
    idx = list(finger.q_indices)
    seen = set()
    for i in range(120):
        qn = None if q_near is None else (q_near if q_near.ndim == 1 else q_near[i])
        ref = hand.neutral()[idx] if qn is None else qn[idx]
        try:
            res = closed_form(hand, finger, C[i], W[i], q_near=qn, respect_limits=respect_limits)
        except UnreachableTarget as exc:
            seen.add("unreachable")
            assert not batch.reachable[i] and not batch.within_limits[i]
            assert batch.distance[i] == pytest.approx(exc.distance, rel=1e-12, abs=0)
            assert np.array_equal(batch.q[i], ref)
            assert not batch.branch_reachable[i].any() and not batch.branch_valid[i].any()
            assert np.array_equal(batch.branch_q[i], np.broadcast_to(ref, (4, 4)))
            continue
        except OutsideJointLimits:
            seen.add("limits")
            assert respect_limits
            res = closed_form(hand, finger, C[i], W[i], q_near=qn, respect_limits=False)
            assert not res.solution.within_limits
        else:
            seen.add("ok")
        sol = res.solution
        assert batch.reachable[i] and batch.distance[i] == 0.0
        assert np.allclose(batch.q[i], sol.q, rtol=0, atol=1e-14)
        assert BRANCHES[batch.branch[i]] == (sol.reach, sol.elbow)
        assert batch.within_limits[i] == sol.within_limits
        by_label = {(b.reach, b.elbow): b for b in res.branches}
        for k, label in enumerate(BRANCHES):
            assert batch.branch_reachable[i, k] == (label in by_label)
            if label in by_label:
                assert np.allclose(batch.branch_q[i, k], by_label[label].q, rtol=0, atol=1e-14)
                assert batch.branch_valid[i, k] == by_label[label].within_limits
            else:
                assert np.array_equal(batch.branch_q[i, k], ref) and not batch.branch_valid[i, k]
    assert seen == ({"ok", "unreachable", "limits"} if respect_limits else {"ok", "unreachable"})


def test_batch_without_branch_arrays_and_empty_batch() -> None:
    hand = hand_of("prototype")
    rng = np.random.default_rng(6)
    _, C, W, _ = target_rows(hand, hand.finger("B"), 50, rng)
    full = closed_form_batch(hand, "B", C, W, branches=True)
    lean = closed_form_batch(hand, "B", C, W)
    assert lean.branch_q is None
    for field in ("q", "branch", "reachable", "within_limits", "distance", "branch_reachable", "branch_valid"):
        assert np.array_equal(getattr(full, field), getattr(lean, field))
    empty = closed_form_batch(hand, "B", np.empty((0, 3)), np.empty(0))
    assert empty.q.shape == (0, 4) and empty.reachable.shape == (0,)


@pytest.mark.parametrize("workers", [1, 2])
def test_large_batch_uses_several_chunks_and_agrees_with_small_ones(
    workers: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    """More targets than one chunk, serial or on threads: the answers of small pieces."""
    monkeypatch.setattr(importlib.import_module("graspopt.solvers.closed_form"), "_WORKERS", workers)
    hand = hand_of("allegro-right")
    rng = np.random.default_rng(7)
    qs, C, W, _ = target_rows(hand, hand.finger("ring"), 300, rng)
    reps = 140  # 42 000 targets: several chunks of the batch driver
    big = closed_form_batch(hand, "ring", np.tile(C, (reps, 1)), np.tile(W, reps), q_near=np.tile(qs, (reps, 1)))
    small = closed_form_batch(hand, "ring", C, W, q_near=qs)
    for field in ("q", "branch", "reachable", "within_limits", "distance"):
        tiled = np.tile(getattr(small, field), (reps, 1) if field == "q" else reps)
        assert np.array_equal(getattr(big, field), tiled), field


# ---------------------------------------------------------------------------- workspace


def annulus_distance(hand: Hand, finger: Finger, t: np.ndarray, omega: float) -> float:
    """Distance of ``t`` outside the contact workspace at distal angle ω, from FK alone.

    In the finger plane at θ1 the contacts with distal angle ω fill the annulus of radii
    |L2 − L3| and L2 + L3 around ``joint 2 + L4 (cos ω, sin ω)``. The plane through ``t`` is
    reached at θ1 and θ1 + π. Radii and centres come from Pinocchio FK of the stretched
    (θ3 = 0) and folded (θ3 = π) finger; θ4 = π/2 − ω − θ2 − θ3 gives the distal angle ω on
    both hands (tests/test_hand.py checks that relation).
    """
    q = hand.neutral()
    idx = list(finger.q_indices)
    q[idx] = 0.0
    _, _, data = fk(hand, finger, q)
    M1 = data.oMi[finger.joint_ids[0]]  # θ1 = 0
    d = t - M1.translation
    theta1 = math.atan2(float(d @ M1.rotation[:, 1]), float(d @ M1.rotation[:, 0]))
    best = math.inf
    for t1 in (theta1, theta1 + math.pi):
        radii, centre = [], None
        for t3 in (0.0, math.pi):
            q[idx] = [t1, 0.0, t3, math.pi / 2 - omega - t3]
            c, w, data = fk(hand, finger, q)
            assert abs(wrap(w - omega)) < 1e-12
            p2 = data.oMi[finger.joint_ids[1]].translation
            p4 = data.oMi[finger.joint_ids[3]].translation
            radii.append(float(np.linalg.norm(p4 - p2)))
            centre = c - (p4 - p2)
        r = float(np.linalg.norm(t - centre))
        outer, inner = radii
        best = min(best, max(r - outer, inner - r, 0.0))
    return best


@pytest.mark.parametrize(("source", "name"), CASES)
def test_unreachable_distance_matches_the_wrist_annulus(source: str, name: str) -> None:
    hand = hand_of(source)
    finger = hand.finger(name)
    rng = np.random.default_rng(8)
    outside = 0
    for _ in range(40):
        c, omega, _ = fk(hand, finger, rng.uniform(hand.lower, hand.upper))
        t = c + rng.normal(size=3) * rng.choice([0.005, 0.03, 0.3])
        omega = omega + rng.normal() * 0.5
        expected = annulus_distance(hand, finger, t, omega)
        if expected > 1e-9:
            outside += 1
            with pytest.raises(UnreachableTarget, match=rf"finger '{name}': target .* mm is unreachable") as info:
                closed_form(hand, finger, t, omega)
            assert info.value.distance == pytest.approx(expected, rel=0, abs=1e-13)
            assert info.value.finger == name and np.allclose(info.value.point, t, rtol=0, atol=0)
        elif expected == 0.0:
            res = closed_form(hand, finger, t, omega, respect_limits=False)
            for b in res.branches:
                c2, w2, _ = fk(hand, finger, b.apply(hand, hand.neutral()))
                assert np.max(np.abs(c2 - t)) <= C_TOL and abs(wrap(w2 - omega)) <= W_TOL
    assert outside >= 10


@pytest.mark.parametrize(("source", "name"), [CASES[0], CASES[3]])
@pytest.mark.parametrize("side", ["outer", "inner"])
@pytest.mark.parametrize("d", [1e-9, 1e-6, 1e-3])
def test_distance_just_outside_the_boundary(source: str, name: str, side: str, d: float) -> None:
    """A boundary contact pushed out along the boundary normal by d is d outside, not clamped.

    Outer: the stretched elbow (θ3 = 0) pushed further out. Inner: the folded elbow (θ3 = π)
    pushed into the hole, with ω = π/2 so that the hole of the θ1 + π plane (mirrored about
    the yaw axis, on which joint 2 lies on both hands) is the same hole: elsewhere the other
    plane's annulus covers most of it.
    """
    hand = hand_of(source)
    finger = hand.finger(name)
    rng = np.random.default_rng(9)
    idx = list(finger.q_indices)
    for _ in range(5):
        q = hand.neutral()
        t2 = rng.uniform(0.2, 1.2)
        if side == "outer":
            q[idx] = [rng.uniform(-0.4, 0.4), t2, 0.0, rng.uniform(-1, 0)]
        else:
            q[idx] = [rng.uniform(-0.4, 0.4), t2, math.pi, -t2 - math.pi]
        c0, omega, data = fk(hand, finger, q)
        p2 = data.oMi[finger.joint_ids[1]].translation
        p4 = data.oMi[finger.joint_ids[3]].translation
        n = (p4 - p2) / np.linalg.norm(p4 - p2) * (1.0 if side == "outer" else -1.0)
        t = c0 + d * n
        assert annulus_distance(hand, finger, t, omega) == pytest.approx(d, rel=1e-6, abs=1e-15)
        with pytest.raises(UnreachableTarget) as info:
            closed_form(hand, finger, t, omega)
        assert info.value.distance == pytest.approx(d, rel=1e-6, abs=2e-15)
        # Every point nearer than the distance is unreachable; the boundary point is reachable.
        u = rng.normal(size=(64, 3))
        ball = t + 0.999 * d * u / np.linalg.norm(u, axis=1, keepdims=True)
        out = closed_form_batch(hand, finger, ball, np.full(64, omega))
        assert not out.reachable.any()
        assert closed_form_batch(hand, finger, c0[None], np.array([omega])).reachable[0]


def test_acos_tolerance_is_about_1e_12() -> None:
    assert 0 < ACOS_TOLERANCE <= 1e-11


@pytest.mark.parametrize(("source", "name"), [CASES[1], CASES[4]])
def test_batch_masks_unreachable_targets_without_nan(source: str, name: str) -> None:
    hand = hand_of(source)
    finger = hand.finger(name)
    rng = np.random.default_rng(10)
    qs, C, W, kind = target_rows(hand, finger, 200, rng)
    C[:20] = rng.normal(size=(20, 3)) * 10.0  # far away
    C[20:30] = hand.contact_points(qs[20:30])[name]  # reachable, with an impossible distal angle pairing:
    W[20:30] += math.pi  # the wrist moves 2 L4 away
    for q_near in (None, qs):
        out = closed_form_batch(hand, finger, C, W, q_near=q_near, branches=True)
        for field in dataclasses.fields(out):
            value = getattr(out, field.name)
            if isinstance(value, np.ndarray):
                assert not (value.dtype.kind == "f" and np.isnan(value).any()), field.name
        assert not out.reachable[:20].any()
        bad = ~out.reachable
        assert (out.distance[bad] > 0).all() and (out.distance[~bad] == 0).all()
        assert np.isfinite(out.distance).all()
        ref = (
            np.broadcast_to(hand.neutral()[list(finger.q_indices)], (200, 4))
            if q_near is None
            else q_near[:, list(finger.q_indices)]
        )
        assert np.array_equal(out.q[bad], ref[bad])
        expected = [annulus_distance(hand, finger, C[i], W[i]) for i in np.flatnonzero(bad)[:40]]
        assert np.allclose(out.distance[bad][:40], expected, rtol=0, atol=1e-12)


# ---------------------------------------------------------------------------- limits and branches


def test_outside_joint_limits_names_the_joint() -> None:
    hand = hand_of("prototype")
    finger = hand.finger("A")
    q = hand.neutral()
    q[:4] = [math.radians(80), 0.5, 0.6, -0.4]  # θ1 beyond +60°; θ1 − π = −100° too
    c, omega, _ = fk(hand, finger, q)
    with pytest.raises(
        OutsideJointLimits,
        match=r"joint 'A_joint1' would be at 1\.396263 rad, outside its limits \[-1\.047198, 1\.047198\]",
    ) as info:
        closed_form(hand, finger, c, omega, q_near=q)
    assert info.value.joint == "A_joint1" and info.value.value == pytest.approx(math.radians(80))
    assert info.value.upper == pytest.approx(math.radians(60))
    res = closed_form(hand, finger, c, omega, q_near=q, respect_limits=False)
    assert not res.solution.within_limits and np.allclose(res.solution.q, q[:4], atol=Q_TOL)
    assert_reproduces(hand, res.solution, q, c, omega)
    batch = closed_form_batch(hand, finger, c[None], np.array([omega]), q_near=q)
    assert batch.reachable[0] and not batch.within_limits[0] and not batch.branch_valid[0].any()
    assert np.allclose(batch.q[0], q[:4], atol=Q_TOL)


def test_limits_choose_the_valid_branch_over_the_nearest() -> None:
    hand = hand_of("prototype")
    finger = hand.finger("B")
    q = hand.neutral()
    q[4:] = [0.2, 0.3, math.radians(100), -0.5]
    c, omega, _ = fk(hand, finger, q)
    mirrored = next(
        b for b in closed_form(hand, finger, c, omega, respect_limits=False).branches if (b.reach, b.elbow) == (1, -1)
    )
    assert not mirrored.within_limits and mirrored.q[2] == pytest.approx(-math.radians(100))
    # A current configuration within the limits but nearer the out-of-limits elbow branch.
    q_near = np.clip(mirrored.apply(hand, q), hand.lower, hand.upper)
    assert np.sum((mirrored.q - q_near[4:]) ** 2) < np.sum((q[4:] - q_near[4:]) ** 2)
    chosen = closed_form(hand, finger, c, omega, q_near=q_near).solution
    assert (chosen.reach, chosen.elbow) == (1, 1) and chosen.within_limits
    assert np.allclose(chosen.q, q[4:], atol=Q_TOL)
    free = closed_form(hand, finger, c, omega, q_near=q_near, respect_limits=False).solution
    assert (free.reach, free.elbow) == (1, -1) and not free.within_limits
    assert np.allclose(free.q, mirrored.q, atol=1e-12)
    for respect, label in ((True, (1, 1)), (False, (1, -1))):
        batch = closed_form_batch(hand, finger, c[None], np.array([omega]), q_near=q_near, respect_limits=respect)
        assert BRANCHES[batch.branch[0]] == label and batch.within_limits[0] == respect


def test_a_far_q_near_does_not_hide_the_in_limits_representative() -> None:
    hand = hand_of("prototype")
    finger = hand.finger("B")
    q = hand.neutral()
    q[4:] = [0.2, 0.3, math.radians(100), -0.5]
    c, omega, _ = fk(hand, finger, q)
    q_far = q.copy()
    q_far[6] = -math.radians(100)  # θ3 200° away: 100° is taken as −260°, outside [−20°, 120°]
    sol = closed_form(hand, finger, c, omega, q_near=q_far).solution
    assert sol.within_limits and np.allclose(sol.q, q[4:], atol=Q_TOL)


@pytest.mark.parametrize(("source", "name"), [CASES[0], CASES[2]])
def test_branch_labels(source: str, name: str) -> None:
    """elbow +1 is the paper's branch a (θ3 > 0 on both hands); reach +1 has the contact in front.

    θ3 = elbow · acos(κ) on both hands (ψ3 = ψ2, s3 = +1), so sin θ3 has the elbow's sign;
    branch a's θ3 in (0, π) stays there when wrapped near the middle of the θ3 range, branch
    b's −acos(κ) may be wrapped to 2π − acos(κ) when acos(κ) is large (reach −1 branches).
    """
    hand = hand_of(source)
    finger = hand.finger(name)
    rng = np.random.default_rng(12)
    for _ in range(30):
        q = rng.uniform(hand.lower, hand.upper)
        c, omega, _ = fk(hand, finger, q)
        for b in closed_form(hand, finger, c, omega, respect_limits=False).branches:
            assert b.elbow * math.sin(b.q[2]) > 0
            if b.elbow > 0:
                assert 0 < b.q[2] < math.pi
            _, _, data = fk(hand, finger, b.apply(hand, q))
            M1 = data.oMi[finger.joint_ids[0]]
            front = float((c - M1.translation) @ M1.rotation[:, 0])  # along e_x at this θ1
            assert b.reach * front > 0


# ---------------------------------------------------------------------------- the paper's signs


def paper_planar_fk(l2: float, l3: float, l4: float, t2: float, t3: float, t4: float) -> np.ndarray:
    """Eqs. (2)–(3) read forwards: angles from x towards z, each joint adding to the last."""
    a = np.array([l2 * math.cos(t2) + l3 * math.cos(t2 + t3), l2 * math.sin(t2) + l3 * math.sin(t2 + t3)])
    return a + l4 * np.array([math.cos(t2 + t3 + t4), math.sin(t2 + t3 + t4)])


def test_printed_eq_8_does_not_round_trip_in_the_papers_own_frame() -> None:
    """Eqs. (2)–(7) as printed (atan as atan2), then θ4 by eq. (8) and by its correction."""
    l2, l3, l4 = PROTOTYPE.l2, PROTOTYPE.l3, PROTOTYPE.l4
    rng = np.random.default_rng(13)
    for _ in range(20):
        t2, t3, t4 = rng.uniform(0.2, 1.2), rng.uniform(0.2, 1.5), rng.uniform(-1.0, 1.0)
        c = paper_planar_fk(l2, l3, l4, t2, t3, t4)
        omega = t2 + t3 + t4  # the angle of L4 in eqs. (2)–(3)
        ax, az = c[0] - l4 * math.cos(omega), c[1] - l4 * math.sin(omega)
        t3a = math.acos((ax * ax + az * az - l2 * l2 - l3 * l3) / (2 * l2 * l3))  # eq. (4)
        t2a = math.atan2(az, ax) - math.atan2(l3 * math.sin(t3a), l2 + l3 * math.cos(t3a))  # eq. (6)
        printed = -omega - t2a - t3a  # eq. (8)
        corrected = omega - t2a - t3a
        assert np.allclose([t2a, t3a, corrected], [t2, t3, t4], atol=1e-12)
        assert np.linalg.norm(paper_planar_fk(l2, l3, l4, t2a, t3a, corrected) - c) < 1e-15
        assert np.linalg.norm(paper_planar_fk(l2, l3, l4, t2a, t3a, printed) - c) > 1e-3


def test_our_eq_8_round_trips_on_the_urdf_and_the_printed_one_does_not() -> None:
    """Prototype (ψ = π/2, right-handed flexion): θ4 = π/2 − ω − θ2 − θ3, as the docstring says.

    The printed eq. (8) fails both read literally on the URDF's joint values (θ4 = −ω − θ2 − θ3,
    off by the constant π/2) and carried over through θ_paper = ψ − θ_urdf (θ4 = π/2 + ω − θ2 − θ3,
    off in the sign of ω).
    """
    hand = hand_of("prototype")
    finger = hand.finger("A")
    rng = np.random.default_rng(14)
    tested = 0
    while tested < 20:
        q = rng.uniform(hand.lower, hand.upper)
        c, omega, _ = fk(hand, finger, q)
        if abs(math.sin(omega)) < 0.2:
            continue
        tested += 1
        for b in closed_form(hand, finger, c, omega, respect_limits=False).branches:
            t1, t2, t3, t4 = b.q
            assert abs(wrap(t4 - (math.pi / 2 - omega - t2 - t3))) < 1e-12
            for wrong in (-omega - t2 - t3, math.pi / 2 + omega - t2 - t3):
                bad = b.apply(hand, q)
                bad[finger.q_indices[3]] = wrong
                c_bad, _, _ = fk(hand, finger, bad)
                assert np.linalg.norm(c_bad - c) > 1e-3
            assert_reproduces(hand, b, q, c, omega)


def test_eq_10_is_atan2_with_a_second_branch() -> None:
    """θ1 = atan2(y, x) for reach +1 and atan2(y, x) + π for reach −1 ("add π when a_x < 0")."""
    hand = hand_of("prototype")
    finger = hand.finger("A")
    rng = np.random.default_rng(15)
    q0 = hand.neutral()
    q0[:4] = 0.0
    _, _, data = fk(hand, finger, q0)
    M1 = data.oMi[finger.joint_ids[0]]
    behind = 0
    for _ in range(40):
        q = rng.uniform(hand.lower, hand.upper)
        q[1] = rng.uniform(-0.78, 0.3)  # let the contact also fall behind the yaw axis
        c, omega, _ = fk(hand, finger, q)
        x, y = (c - M1.translation) @ M1.rotation[:, 0], (c - M1.translation) @ M1.rotation[:, 1]
        res = closed_form(hand, finger, c, omega, respect_limits=False)
        for b in res.branches:
            assert abs(wrap(b.q[0] - math.atan2(y, x) - (0.0 if b.reach > 0 else math.pi))) < 1e-12
        if x < 0:
            behind += 1
            assert abs(wrap(math.atan(y / x) - math.atan2(y, x))) == pytest.approx(math.pi)
    assert behind > 0


# ---------------------------------------------------------------------------- inputs


def test_q_near_of_the_wrong_length() -> None:
    hand = hand_of("prototype")
    with pytest.raises(
        InvalidInput,
        match=r"q_near: expected the whole hand's configuration \(8 values, joints A_joint1.*got 4 values; "
        r"finger 'A' reads q\[\[0, 1, 2, 3\]\]",
    ):
        closed_form(hand, "A", [0.0, 0.0, 0.1], 1.0, q_near=np.zeros(4))
    with pytest.raises(InvalidInput, match=r"q_near: expected the whole hand's configuration \(8 values"):
        closed_form_batch(hand, "A", np.zeros((3, 3)), np.zeros(3), q_near=np.zeros((3, 7)))
    with pytest.raises(InvalidInput, match=r"q_near: expected \(8,\) or \(3, 8\), got \(2, 8\)"):
        closed_form_batch(hand, "A", np.zeros((3, 3)), np.zeros(3), q_near=np.zeros((2, 8)))
    q = hand.neutral()
    q[2] = np.nan
    with pytest.raises(InvalidInput, match=r"expected finite values, got nan"):
        closed_form(hand, "A", [0.0, 0.0, 0.1], 1.0, q_near=q)


def test_bad_targets() -> None:
    hand = hand_of("prototype")
    with pytest.raises(InvalidInput, match=r"point: expected shape \(3,\), got \(2, 3\); use closed_form_batch"):
        closed_form(hand, "A", np.zeros((2, 3)), 1.0)
    with pytest.raises(InvalidInput, match=r"expected finite values"):
        closed_form(hand, "A", [0.0, 0.0, 0.1], math.nan)
    with pytest.raises(InvalidInput, match=r"expected finite values"):
        closed_form(hand, "A", [0.0, math.inf, 0.1], 0.0)
    with pytest.raises(InvalidInput, match=r"expected shapes \(N, 3\) and \(N,\), got \(4, 2\) and \(4,\)"):
        closed_form_batch(hand, "A", np.zeros((4, 2)), np.zeros(4))
    with pytest.raises(InvalidInput, match=r"expected shapes \(N, 3\) and \(N,\), got \(4, 3\) and \(3,\)"):
        closed_form_batch(hand, "A", np.zeros((4, 3)), np.zeros(3))
    with pytest.raises(InvalidInput, match=r"expected finite values, got NaN or inf"):
        closed_form_batch(hand, "A", np.full((4, 3), np.nan), np.zeros(4))


@pytest.mark.parametrize("workers", [1, 2])
def test_nan_deep_in_a_large_batch(workers: int, monkeypatch: pytest.MonkeyPatch) -> None:
    """The NaN checks run chunk by chunk; a bad value in a late chunk still raises, naming it."""
    monkeypatch.setattr(importlib.import_module("graspopt.solvers.closed_form"), "_WORKERS", workers)
    hand = hand_of("prototype")
    n = 50_000
    C = np.tile([0.0, 0.0, 0.1], (n, 1))
    W = np.ones(n)
    Q = np.tile(hand.neutral(), (n, 1))
    W[-3] = np.inf
    with pytest.raises(InvalidInput, match=r"point, omega: expected finite values, got NaN or inf"):
        closed_form_batch(hand, "A", C, W, q_near=Q)
    W[-3] = 1.0
    Q[-7, 6] = np.nan  # finger B's joint: still the whole configuration is checked
    with pytest.raises(InvalidInput, match=r"q: expected finite values, got nan at index \(49993, 6\)"):
        closed_form_batch(hand, "A", C, W, q_near=Q)


def test_results_are_frozen() -> None:
    hand = hand_of("prototype")
    q = hand.neutral()
    c, omega, _ = fk(hand, hand.finger("A"), q)
    res = closed_form(hand, "A", c, omega)
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.solution = res.branches[0]  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.solution.reach = -1  # type: ignore[misc]
    batch = closed_form_batch(hand, "A", c[None], np.array([omega]))
    with pytest.raises(dataclasses.FrozenInstanceError):
        batch.q = batch.q  # type: ignore[misc]


# ---------------------------------------------------------------------------- benchmark


def test_benchmark_script_smoke(capsys: pytest.CaptureFixture[str]) -> None:
    """studies/bench_closed_form.py runs end to end on a tiny batch (it is not a timed test)."""
    bench = runpy.run_path(str(REPO / "studies" / "bench_closed_form.py"))
    args = ["--n", "2000", "--n-single", "50", "--n-iterative", "5", "--repeat", "1", "--json", "--old", "HEAD"]
    bench["main"]([*args, "--first-call", "warm"])
    out = capsys.readouterr().out.strip().splitlines()
    figures = json.loads(out[-1])
    for key in (
        "batch_ns_per_solution",
        "single_call_us",
        "iterative_ik_us_per_solution",
        "ratio_vs_iterative",
        "floor_ns_per_target",
        "ratio_to_floor",
        "single_call_read_us",
        "first_call_s",
        "first_batch_call_s",
    ):
        assert math.isfinite(figures[key]) and figures[key] > 0, key
    assert figures["n"] == 2000 and figures["iterative_converged"] == 5
    ab = figures["old_and_new"]  # the package at HEAD beside this one, interleaved in one process
    assert ab["old_rev"] == "HEAD" and ab["old_single_call_us"] > 0 and ab["new_single_call_us"] > 0


def test_a_batch_in_a_forked_child_does_not_wait_for_the_parents_threads() -> None:
    """A child forked after a threaded batch has no pool threads: its batch runs and equals the parent's.

    The closed form's own ThreadPoolExecutor before graspopt.model.workers hung here (the child's
    executor believed its copied, dead threads would take the chunks).
    """
    import subprocess
    import sys

    script = """
import os, sys
import numpy as np
from graspopt import closed_form_batch, load_hand
hand = load_hand()
rng = np.random.default_rng(0)
P = np.array([0.0, 0.03, 0.14]) + 0.01 * rng.standard_normal((40000, 3))
W = rng.uniform(-1.0, 1.0, 40000)
parent = closed_form_batch(hand, "A", P, W)
pid = os.fork()
if pid == 0:
    child = closed_form_batch(hand, "A", P, W)
    same = np.array_equal(child.q, parent.q) and np.array_equal(child.reachable, parent.reachable)
    os._exit(0 if same else 3)
_, status = os.waitpid(pid, 0)
sys.exit(os.waitstatus_to_exitcode(status))
"""
    done = subprocess.run([sys.executable, "-c", script], timeout=240, capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
