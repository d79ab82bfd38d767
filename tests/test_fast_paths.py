"""Each single-configuration fast path against its reference path, on seeded random inputs.

- the 16-line test of one grasp (``cones._evaluate_one``) against the batch kernel, bit for bit,
  at random configurations, the paper's start (mirror-symmetric: tied lines), r = 0 (all 16
  lines one line), joints at their limits, a straight finger, and short lines (same error);
- ``equilibrium(hand, q)`` against the row of ``equilibrium(hand, Q)``;
- ``Hand.tip_geometry`` (one FK pass for c, d, n) against ``contact_points``,
  ``distal_direction`` and ``pad_normal``, and β against Pinocchio with ``np.cross``.

The closed form's single call against its batch (workspace boundary, q_near beyond a limit,
unreachable rows masked) is ``tests/solvers/test_closed_form.py::test_batch_agrees_with_scalar``.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pinocchio as pin
import pytest

import graspopt as go
from graspopt.contact import cones
from graspopt.contact.fingertips import contact_frames
from graspopt.contact.frames import ContactFrame
from graspopt.errors import InvalidInput
from graspopt.model.structure import joint_axis


@pytest.fixture(scope="module")
def hand() -> go.Hand:
    return go.load_hand("prototype")


@pytest.fixture(scope="module")
def start(hand: go.Hand) -> go.Grasp:
    return go.initial_grasp(hand, go.Sphere())


def _configurations(hand: go.Hand, start: go.Grasp, n: int, seed: int) -> np.ndarray:
    """Near the start, anywhere in the limits, joints at a limit, straight fingers."""
    rng = np.random.default_rng(seed)
    near = np.clip(start.q + rng.uniform(-0.4, 0.4, (n, hand.nq)), hand.lower, hand.upper)
    anywhere = rng.uniform(hand.lower, hand.upper, (n, hand.nq))
    at_limit = near.copy()
    cols = rng.integers(0, hand.nq, n)
    at_limit[np.arange(n), cols] = np.where(rng.random(n) < 0.5, hand.lower[cols], hand.upper[cols])
    straight = near.copy()
    for f in hand.fingers:
        straight[:, list(f.q_indices[2:])] = 0.0  # L2, L3, L4 in one line
    return np.vstack([start.q, near, anywhere, at_limit, straight])


def _row(frame: ContactFrame, i: int) -> ContactFrame:
    return ContactFrame._trusted(frame.point[i], frame.normal[i], frame.tangent1[i], frame.tangent2[i])


def _assert_same(one: cones.PairEquilibrium, ref: cones.PairEquilibrium) -> None:
    for f in dataclasses.fields(one):
        a, b = getattr(one, f.name), getattr(ref, f.name)
        assert a.shape == b.shape and a.dtype == b.dtype, f.name
        assert np.array_equal(a, b), f.name
        assert not a.flags.writeable, f.name


@pytest.mark.parametrize(("mu", "r"), [(0.6834, 0.0042), (0.3, 0.0), (1.7, 0.012), (0.05, 0.001)])
def test_one_grasp_is_the_batch_kernel_bit_for_bit(hand: go.Hand, start: go.Grasp, mu: float, r: float) -> None:
    Q = _configurations(hand, start, 60, seed=int(1000 * mu))
    frames = contact_frames(hand, Q)
    fa, fb = frames["A"], frames["B"]
    batch = cones.pair_equilibrium(fa, fb, mu, r)
    assert 0 < batch.holds.sum() < len(Q)  # both outcomes are exercised
    for i in range(len(Q)):
        _assert_same(cones.pair_equilibrium(_row(fa, i), _row(fb, i), mu, r), batch.select(i))
    # the start is mirror-symmetric: several lines tie for the best; r = 0: all 16 are one line
    assert batch.holding[0].sum() > 1


def test_a_short_line_is_named_as_by_the_batch_kernel() -> None:
    same = ContactFrame([0.0, 0, 0], [1.0, 0, 0], [0, 0, 1.0])
    with pytest.raises(InvalidInput, match=r"line of length 0.0 m at batch index \(\), line 0"):
        cones.pair_equilibrium(same, same, 0.5, 0.0)


def test_equilibrium_of_one_configuration_is_its_batch_row(hand: go.Hand, start: go.Grasp) -> None:
    Q = _configurations(hand, start, 30, seed=7)
    for material in ("ecoflex-00-30", "dragon-skin-30"):
        batch = go.equilibrium(hand, Q, material)
        for i, q in enumerate(Q):
            one = go.equilibrium(hand, q, material)
            assert isinstance(one.holds, bool) and isinstance(one.margin, float)
            assert bool(one.holds) == bool(batch.holds[i])
            assert float(one.margin) == float(batch.margin[i])
            _assert_same(one.pair, batch.pair.select(i))


def test_tip_geometry_is_the_per_quantity_methods(hand: go.Hand, start: go.Grasp) -> None:
    for source in ("prototype", "allegro-right"):
        h = hand if source == "prototype" else go.load_hand(source)
        rng = np.random.default_rng(11)
        Q = rng.uniform(h.lower, h.upper, (40, h.nq))
        Q[0] = h.lower
        Q[1] = h.upper
        data = h.model.createData()
        com = np.array([0.01, -0.02, 0.12])
        for q in Q:
            tips = h.tip_geometry(q)
            points = h.contact_points(q)
            pin.framesForwardKinematics(h.model, data, q)
            for f in h.fingers:
                c, d, n = tips[f.name]
                assert np.array_equal(c, points[f.name])
                assert np.array_equal(d, h.distal_direction(f, q))
                assert np.array_equal(n, h.pad_normal(f, q))
                # independent: Pinocchio's placements and numpy's cross product
                j = f.joint_ids[-1]
                dd = data.oMf[f.contact_frame_id].translation - data.oMi[j].translation
                dd = dd / np.linalg.norm(dd)
                nn = np.cross(data.oMi[j].rotation @ joint_axis(h.model, j), dd)
                nn = nn / np.linalg.norm(nn)
                assert np.array_equal(d, dd) and np.array_equal(n, nn)
                u = com - data.oMf[f.contact_frame_id].translation
                assert go.beta(h, f, q, com) == math.atan2(-float(nn @ u), float(dd @ u))
