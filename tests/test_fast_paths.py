"""Each fast path against its reference path, on seeded random inputs.

- the 16-line test (``contact.lines.grasp_lines``): compiled over a batch by numba against a
  numpy reference written here (the vectorised kernel it replaced), and run in CPython floats
  for one grasp against the batch, bit for bit, at random configurations, the paper's start
  (mirror-symmetric: tied lines), r = 0 (all 16 lines one line), joints at their limits, a
  straight finger, per-grasp μ, and short or non-finite lines (same error, same grasp);
- ``equilibrium(hand, q)`` against the row of ``equilibrium(hand, Q)``, and the planner's
  ``PairAfterFK`` (frames of the step's one FK pass) against ``equilibrium(hand, q)``;
- ``closed_form.unchecked_solution`` (the planner's, FK-checked by the step's pass) against
  ``closed_form``, also at the workspace boundary, a limit and out of reach (same error);
- ``Hand.tip_geometry`` (one FK pass for c, d, n) against ``contact_points``,
  ``distal_direction`` and ``pad_normal``, and β against Pinocchio with ``np.cross``.

The closed form's single call against its batch (workspace boundary, q_near beyond a limit,
unreachable rows masked) is ``tests/solvers/test_closed_form.py::test_batch_agrees_with_scalar``.
"""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys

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


def _reference(fa: ContactFrame, fb: ContactFrame, mu: object, r: object) -> dict[str, np.ndarray]:
    """The 16-line test in vectorised numpy (the kernel numba's replaced): every line, then the best."""
    lam = np.arctan(np.broadcast_to(np.asarray(mu, dtype=float), fa.batch_shape))
    rr = np.broadcast_to(np.asarray(r, dtype=float), fa.batch_shape)[..., None]
    corners = []
    for f in (fa, fb):
        rt1, rt2 = rr * f.tangent1, rr * f.tangent2
        lo, hi = f.point - rt1, f.point + rt1
        corners.append(np.stack([lo - rt2, lo + rt2, hi - rt2, hi + rt2], axis=-2))
    pa, pb = corners
    d = (pb[..., None, :, :] - pa[..., :, None, :]).reshape(pa.shape[:-2] + (16, 3))
    d0, d1, d2 = d[..., 0], d[..., 1], d[..., 2]
    len2 = d0 * d0 + d1 * d1 + d2 * d2
    k2 = np.cos(lam)[..., None] ** 2

    def cos2(n: np.ndarray) -> np.ndarray:
        q = d0 * n[..., None, 0] + d1 * n[..., None, 1] + d2 * n[..., None, 2]
        return q * q / len2

    qa, qb = cos2(fa.normal), cos2(fb.normal)
    worst = np.minimum(qa, qb)
    best = np.argmax(worst, axis=-1)
    holds = np.take_along_axis(worst, best[..., None], -1)[..., 0] >= k2[..., 0]
    db = np.take_along_axis(d, best[..., None, None], -2)[..., 0, :]

    def angle(n: np.ndarray) -> np.ndarray:
        e = np.stack([db[..., 1] * n[..., 2] - db[..., 2] * n[..., 1], db[..., 2] * n[..., 0] - db[..., 0] * n[..., 2],
                      db[..., 0] * n[..., 1] - db[..., 1] * n[..., 0]], -1)  # fmt: skip
        s = np.sqrt(e[..., 0] * e[..., 0] + e[..., 1] * e[..., 1] + e[..., 2] * e[..., 2])
        return np.arctan2(s, np.abs(db[..., 0] * n[..., 0] + db[..., 1] * n[..., 1] + db[..., 2] * n[..., 2]))

    margin = lam - np.maximum(angle(fa.normal), angle(fb.normal))
    margin = np.where(holds, np.maximum(margin, 0.0), np.minimum(margin, np.nextafter(0.0, -1.0)))
    return {
        "points_a": pa, "points_b": pb, "in_cone_a": qa >= k2, "in_cone_b": qb >= k2,
        "holding": (qa >= k2) & (qb >= k2), "margin": margin, "holds": holds, "best_line": best,
        "friction_angle": lam,
    }  # fmt: skip


@pytest.mark.parametrize(("mu", "r"), [(0.6834, 0.0042), (0.3, 0.0), (1.7, 0.012), ("per grasp", 0.001)])
def test_the_compiled_batch_is_the_numpy_reference_bit_for_bit(
    hand: go.Hand, start: go.Grasp, mu: object, r: float
) -> None:
    Q = _configurations(hand, start, 500, seed=3)
    if mu == "per grasp":
        mu = np.random.default_rng(4).uniform(0.05, 2.0, len(Q))
    frames = contact_frames(hand, Q)
    batch = cones.pair_equilibrium(frames["A"], frames["B"], mu, r)
    for name, ref in _reference(frames["A"], frames["B"], mu, r).items():
        got = getattr(batch, name)
        assert got.shape == ref.shape and got.dtype == ref.dtype, name
        assert got.tobytes() == ref.tobytes(), name
    assert 0 < batch.holds.sum() < len(Q)


def _through(python: bool, fn):  # noqa: ANN001, ANN202
    """``fn()`` with small batches in CPython (as before the kernel is loaded) or all compiled."""
    from graspopt.contact import lines

    kernel, small = lines._KERNEL, lines.SMALL_BATCH
    if python:
        lines._KERNEL = None
    else:
        lines.SMALL_BATCH = 0
    try:
        return fn()
    finally:
        if python:
            lines._KERNEL = kernel
        lines.SMALL_BATCH = small


@pytest.mark.parametrize(("mu", "r"), [(0.6834, 0.0042), (0.3, 0.0), ("per grasp", 0.001)])
def test_a_small_batch_in_python_is_the_compiled_kernel_bit_for_bit(
    hand: go.Hand, start: go.Grasp, mu: object, r: float
) -> None:
    from graspopt.contact import lines

    Q = _configurations(hand, start, 60, seed=11)
    frames = contact_frames(hand, Q)
    rng = np.random.default_rng(12)
    cases = [np.arange(k) for k in range(1, lines.SMALL_BATCH + 1)] + [rng.choice(len(Q), 8) for _ in range(20)]
    fields = ("point", "normal", "tangent1", "tangent2")
    calls = []
    real = lines._batch_in_python

    def counted(*args):  # noqa: ANN002, ANN202
        calls.append(1)
        return real(*args)

    for rows in cases:
        fa = ContactFrame._trusted(*(getattr(frames["A"], a)[rows] for a in fields))
        fb = ContactFrame._trusted(*(getattr(frames["B"], a)[rows] for a in fields))
        m = np.random.default_rng(13).uniform(0.05, 2.0, len(rows)) if mu == "per grasp" else mu
        lines._batch_in_python = counted
        try:
            small = _through(True, lambda fa=fa, fb=fb, m=m: cones.pair_equilibrium(fa, fb, m, r))
        finally:
            lines._batch_in_python = real
        compiled = _through(False, lambda fa=fa, fb=fb, m=m: cones.pair_equilibrium(fa, fb, m, r))
        _assert_same(small, compiled)
    assert len(calls) == len(cases)  # every small batch took the CPython path
    compiled_once = _through(False, lambda: lines._compiled())
    assert lines._KERNEL is compiled_once  # once loaded, small batches run compiled (nogil: threads)


def test_a_short_line_in_a_small_batch_is_named_as_the_kernel_names_it(hand: go.Hand, start: go.Grasp) -> None:
    Q = _configurations(hand, start, 6, seed=14)[:6]
    frames = contact_frames(hand, Q)
    point = frames["A"].point.copy()
    point[4] = frames["B"].point[4]  # r = 0 there: line 0 has length 0
    point[2, 0] = np.nan  # an earlier grasp whose lines are not finite
    a = ContactFrame._trusted(point, frames["A"].normal, frames["A"].tangent1, frames["A"].tangent2)
    r = np.where(np.arange(6) == 4, 0.0, 0.002)
    messages = []
    for python in (True, False):

        def call() -> None:
            with pytest.raises(InvalidInput) as info:
                cones.pair_equilibrium(a, frames["B"], 0.5, r)
            messages.append(str(info.value))

        _through(python, call)
    assert messages[0] == messages[1]
    assert messages[0].endswith("at batch index (2,), line 0")


def test_three_finger_equilibrium_does_not_load_the_16_line_kernel() -> None:
    # a synthesis confirms a three-finger grasp with equilibrium(): its 3 pairs run in CPython
    _in_a_fresh_interpreter(
        "import graspopt as go\nfrom graspopt.contact import lines\n"
        "hand = go.load_hand(go.HandParameters(name='t', n_fingers=3))\n"
        "go.equilibrium(hand, hand.neutral(), 'ecoflex-00-30', fingers=('A', 'B', 'C'))\n"
        "assert lines._KERNEL is None\n"
    )


def _in_a_fresh_interpreter(code: str) -> None:
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False)
    assert done.returncode == 0, done.stderr


def test_a_short_or_non_finite_line_is_named_at_its_grasp(hand: go.Hand, start: go.Grasp) -> None:
    Q = _configurations(hand, start, 3000, seed=5)
    frames = contact_frames(hand, Q)
    r = np.where(np.arange(len(Q)) == 2500, 0.0, 0.002)
    for bad, value, length in ((2500, None, "0.0"), (2700, np.inf, "inf")):
        point = frames["A"].point.copy()
        if value is None:
            point[bad] = frames["B"].point[bad]  # r = 0 there: all 16 lines of length 0
        else:
            point[bad, 1] = value  # not finite
            point[2900, 0] = np.nan  # a later one: the first is named
        a = ContactFrame._trusted(point, frames["A"].normal, frames["A"].tangent1, frames["A"].tangent2)
        with pytest.raises(InvalidInput, match=rf"line of length {length} m at batch index \({bad},\), line 0$"):
            cones.pair_equilibrium(a, frames["B"], 0.5, r)


def test_the_kernels_compile_without_a_writable_cache(monkeypatch: pytest.MonkeyPatch) -> None:
    import numba

    from graspopt.contact import lines
    from graspopt.model import kinematics
    from graspopt.model.jit import Kernel

    calls = []

    def njit(*args, **kwargs):  # noqa: ANN002, ANN003, ANN202 - as numba does when no cache location is writable
        calls.append(kwargs.get("cache"))
        if kwargs.get("cache"):
            raise RuntimeError("cannot cache function '_batch': no locator available")
        return lambda fn: ("compiled for this process", fn)

    monkeypatch.setattr(numba, "njit", njit)
    for kernel in (lines._BATCH, lines._ONE_FK, lines._BATCH_FK, kinematics._POSES, kinematics._FRAMES):
        fresh = Kernel(kernel.function, kernel.signature, kernel.helpers)  # not the module's: no state changed
        assert fresh.get() == ("compiled for this process", kernel.function)
    assert calls == [True, False] * 5


def test_the_kernels_leave_the_warning_filters_alone() -> None:
    # a fresh interpreter, numpy imported (it adds filters of its own): numba's first import adds none
    _in_a_fresh_interpreter(
        "import warnings\nfrom graspopt.contact import lines\nbefore = list(warnings.filters)\n"
        "lines._BATCH.get()\nlines._ONE_FK.get()\nimport sys\nassert 'numba' in sys.modules\n"
        "assert list(warnings.filters) == before, [f for f in warnings.filters if f not in before]\n"
    )


def test_the_planners_pair_after_fk_is_equilibrium(hand: go.Hand, start: go.Grasp) -> None:
    from graspopt.contact.equilibrium import PairAfterFK

    Q = _configurations(hand, start, 20, seed=9)
    for material in ("ecoflex-00-30", "dragon-skin-30"):
        pair = PairAfterFK(hand, material, ("A", "B"))
        for q in Q:
            hand.tip_geometry(q)  # the planner's one FK pass of the step
            got, ref = pair(), go.equilibrium(hand, q, material, fingers=("A", "B"))
            assert (got.holds, got.margin, got.fingers, got.contact) == (
                ref.holds,
                ref.margin,
                ref.fingers,
                ref.contact,
            )
            _assert_same(got.pair, ref.pair)
    with pytest.raises(InvalidInput, match="two distinct fingers"):
        PairAfterFK(hand, "ecoflex-00-30", ("A", "A"))


def test_the_planners_unchecked_solution_is_closed_forms(hand: go.Hand, start: go.Grasp) -> None:
    from graspopt.solvers.closed_form import closed_form, unchecked_solution

    rng = np.random.default_rng(13)
    qs = _configurations(hand, start, 60, seed=13)
    for f in hand.fingers:
        for i, q in enumerate(qs):
            point, omega = hand.contact_points(q)[f.name], hand.distal_angle(f, q)
            if i % 3 == 1:  # beyond the workspace's edge (unreachable) or just inside it
                point = point + rng.uniform(-0.05, 0.05, 3)
            near = qs[(i + 7) % len(qs)]
            try:
                ref = closed_form(hand, f.name, point, omega, q_near=near).solution
            except go.errors.GraspoptError as exc:
                with pytest.raises(type(exc)) as raised:
                    unchecked_solution(hand, f.name, point, omega, q_near=near)
                assert str(raised.value) == str(exc)
                continue
            got = unchecked_solution(hand, f.name, point, omega, q_near=near)
            assert got is not None and (got.reach, got.elbow, got.within_limits) == (
                ref.reach,
                ref.elbow,
                ref.within_limits,
            )
            assert got.q.tobytes() == ref.q.tobytes()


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


def test_a_kernel_that_calls_another_modules_helpers_is_keyed_to_their_source() -> None:
    """numba's disk cache keys a kernel to its own file only: one calling helpers of other modules
    must hold a source stamp in its closure (graspopt.model.jit), or an edit of those helpers (or of a
    constant they read, such as polish.FK_TOLERANCE) would run stale machine code."""
    import importlib

    from graspopt.model.jit import Kernel

    names = ("graspopt.model.kinematics", "graspopt.contact.lines", "graspopt.solvers.closed_form_core")
    kernels = [
        (f"{name}.{attr}", k)
        for name in (*names, "graspopt.planning.step_kernel")
        for attr, k in vars(importlib.import_module(name)).items()
        if isinstance(k, Kernel)
    ]
    assert len(kernels) >= 8
    for label, k in kernels:
        own = k.function.__module__
        todo, called = list(k.helpers), {}
        while todo:  # the helpers and their own helpers, as Kernel registers them
            h = todo.pop()
            h = h[0] if isinstance(h, tuple) else h
            if id(h) not in called:
                called[id(h)] = h
                todo.extend(getattr(h, "kernel_helpers", ()))
        foreign = {h.__module__ for h in called.values()} - {own}
        stamped = any(isinstance(c.cell_contents, int) for c in (k.function.__closure__ or ()))
        assert stamped or not foreign, f"{label}: calls helpers of {sorted(foreign)} without a source stamp"
