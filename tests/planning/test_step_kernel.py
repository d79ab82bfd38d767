"""The planner's compiled two-finger step (``planning.step_kernel``) against the reference Python path.

Reference: :class:`PlanSteps` (``at``, ``closed_form``, ``frames``, ``checked``, ``measures``) and
:class:`PairAfterFK`, the path every step took before and still takes when the kernel does not
finish it. Seeded random steps from the start, from every joint at each limit, from straight
fingers and random starts, small steps and steps to and beyond the workspace's edge (the
kernel then hands the step back: None, and the reference path raises); the kernel against its
own Python source run by CPython, bit for bit; whole plans (paper tasks, random, failing,
adaptive, CasADi) with the kernel and without it, leaf by leaf; the lazy record.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import graspopt as go
from graspopt.contact.equilibrium import PairAfterFK
from graspopt.errors import GraspoptError
from graspopt.model.generator import HandParameters
from graspopt.model.grasp import assemble_grasp, omega_keeping_beta
from graspopt.planning import step_kernel
from graspopt.planning.domain import analytic_domain
from graspopt.planning.planner import PlanStep, plan
from graspopt.planning.step_kernel import O_Q, CompiledSteps
from graspopt.planning.stepping import PlanSteps

from helpers import plan_starts

MATERIAL = "ecoflex-00-30"


@pytest.fixture(scope="module")
def grasps(starts: dict) -> list[go.Grasp]:
    """The prototype's two grasps and one of a hand whose joints turn ±3.5 rad (every branch within its limits)."""
    wide = go.load_hand(HandParameters(name="wide", limits=((-3.5, 3.5),) * 4))
    return [starts["sphere"], starts["cube"], go.initial_grasp(wide, go.Sphere())]


def _kit(hand: go.Hand, grasp: go.Grasp, disp: go.Displacement) -> PlanSteps:
    contact = go.resolve_contact(MATERIAL)
    domains = {f: analytic_domain(hand, grasp, contact, f) for f in grasp.fingers if hand.is_paper_structured(f)}
    return PlanSteps(hand, grasp, disp, domains, all(hand.is_paper_structured(f) for f in grasp.fingers))


def _reference(kit: PlanSteps, pair: PairAfterFK, s: float, q_prev: np.ndarray):  # noqa: ANN202
    """The step by the reference path: its record's fields, or the error's (type, message)."""
    com, targets = kit.at(s)
    try:
        q, branches, unchecked = kit.closed_form(targets, com, q_prev)
        frames = kit.frames(q)
        kit.checked(frames, targets, unchecked)
    except GraspoptError as exc:
        return type(exc), str(exc)
    contacts, beta_error, in_domain = kit.measures(frames, com, q)
    return {
        "q": q,
        "com": com,
        "targets": targets,
        "branch": branches,
        "contacts": contacts,
        "beta_error": beta_error,
        "theta1_in_domain": in_domain,
        "equilibrium": pair(frames),
    }


def _same_equilibrium(a, b) -> None:  # noqa: ANN001
    """Two GraspEquilibrium of two fingers: verdict, margin and every array of the pair."""
    assert (a.fingers, a.contact, a.holds, a.pairwise, a.wrench) == (b.fingers, b.contact, b.holds, None, None)
    assert type(a.holds) is bool and type(a.margin) is float
    assert a.margin == pytest.approx(b.margin, abs=1e-12)
    for name in ("points_a", "points_b", "normal_a", "normal_b"):
        np.testing.assert_allclose(getattr(a.pair, name), getattr(b.pair, name), rtol=0, atol=1e-15)
    for name in ("in_cone_a", "in_cone_b", "holding", "holds", "best_line", "friction_angle"):
        np.testing.assert_array_equal(getattr(a.pair, name), getattr(b.pair, name))
        assert getattr(a.pair, name).dtype == getattr(b.pair, name).dtype


def _same_record(step, ref: dict) -> None:  # noqa: ANN001
    np.testing.assert_array_equal(step.q, ref["q"])  # the same core on the same numbers: bit for bit
    np.testing.assert_array_equal(step.com, ref["com"])
    assert step.targets.keys() == ref["targets"].keys()
    for f, t in ref["targets"].items():
        np.testing.assert_array_equal(step.targets[f], t)
        np.testing.assert_allclose(step.contacts[f], ref["contacts"][f], rtol=0, atol=1e-15)
        assert step.beta_error[f] == pytest.approx(ref["beta_error"][f], abs=1e-14)
    assert dict(step.branch) == ref["branch"]
    assert dict(step.theta1_in_domain) == ref["theta1_in_domain"]
    assert {type(v) for v in step.theta1_in_domain.values()} <= {bool}
    _same_equilibrium(step.equilibrium, ref["equilibrium"])


def test_the_compiled_step_is_the_reference_path(grasps: list) -> None:
    """Solved steps: the same record; steps the reference path refuses: handed back (None), edge cases included."""
    rng = np.random.default_rng(11)
    solved, refused, branches, in_domain = 0, set(), set(), set()
    for grasp in grasps:
        hand = grasp.hand
        pair = PairAfterFK(hand, MATERIAL, grasp.fingers)
        for q_prev in plan_starts(hand, grasp, rng, near=4, anywhere=4):
            # small steps; the large ones reach the workspace's edge, a limit, and beyond
            for scale in (1e-4, 1e-3, 3e-3, 0.02, 0.08, 0.3):
                axis = grasp.contacts["B"] - grasp.contacts["A"]
                w = rng.uniform(-scale, scale, 3) * 5
                w -= (w @ axis) / (axis @ axis) * axis  # a rotation the two contacts can impose
                disp = go.Displacement(translation=rng.uniform(-scale, scale, 3), rotation_vector=w)
                kit = _kit(hand, grasp, disp)
                steps = CompiledSteps(kit, go.resolve_contact(MATERIAL), PlanStep, True)
                s = float(rng.choice([1.0, rng.uniform(0.05, 1.0)]))
                ref, step = _reference(kit, pair, s, q_prev), steps.step(7, s, q_prev)
                if isinstance(ref, tuple):
                    assert step is None, ref
                    refused.add(ref[0].__name__)
                    continue
                assert step is not None
                assert (step.index, step.fraction, step.redundancy) == (7, s, "fixed-beta")
                _same_record(step, ref)
                solved += 1
                branches.update(step.branch.values())
                in_domain.update(step.theta1_in_domain.values())
    assert solved > 200 and refused >= {"UnreachableTarget", "OutsideJointLimits"}, (solved, refused)
    assert branches == {(1, 1), (1, -1), (-1, 1), (-1, -1)} and in_domain == {True, False}, (branches, in_domain)


def test_the_kernel_is_its_python_source_bit_for_bit(grasps: list) -> None:
    """The compiled kernel and the same Python function run by CPython: the same status and output, bit for bit."""
    python_step = step_kernel._kernel(1)  # noqa: SLF001 - the kernel's source, uncompiled
    rng = np.random.default_rng(5)
    statuses = set()
    for grasp in grasps:
        hand = grasp.hand
        for q_prev in plan_starts(hand, grasp, rng, near=4, anywhere=4)[::2]:
            disp = go.Displacement(translation=rng.uniform(-0.05, 0.05, 3), rotation_vector=(0.0, 0.3, -0.2))
            steps = CompiledSteps(_kit(hand, grasp, disp), go.resolve_contact(MATERIAL), PlanStep, True)
            for s, solve in ((0.1, True), (1.0, True), (0.5, False)):
                outs = []
                for run in (steps.kernel, python_step):
                    out = np.zeros(steps.size)
                    rotation = steps.kit.rotation_at(s)
                    out[step_kernel.O_TARGETS : step_kernel.O_TARGETS + 3] = rotation.dot(steps.relative[0])
                    out[step_kernel.O_TARGETS + 3 : step_kernel.O_TARGETS + 6] = rotation.dot(steps.relative[1])
                    outs.append((run(steps.k, steps.tape, q_prev, s, solve, out), out))
                (got, out), (want, ref) = outs
                assert got == want
                assert out.tobytes() == ref.tobytes()
                statuses.add(got[0])
    assert {step_kernel.OK, step_kernel.UNREACHABLE} <= statuses, statuses


def test_the_record_of_an_nlp_step_is_the_reference_record(grasps: list, allegro: go.Hand) -> None:
    """The kernel's second half at a given q (the CasADi step): contacts, β, θ1 in domain (at its bounds), the pair.

    Also on the Allegro's index (paper-structured, an empty sub domain) and thumb (not: no domain).
    """
    rng = np.random.default_rng(8)
    q = rng.uniform(allegro.lower, allegro.upper)
    c = allegro.contact_points(q)
    obj = go.Sphere().moved_to(0.5 * (c["index"] + c["thumb"]))
    flags = set()
    for grasp in [*grasps, assemble_grasp(allegro, obj, q, ("index", "thumb"))]:
        hand = grasp.hand
        kit = _kit(hand, grasp, go.Displacement(translation=(0.004, -0.002, 0.006), rotation_vector=(0.0, 0.2, 0.1)))
        steps = CompiledSteps(kit, go.resolve_contact(MATERIAL), PlanStep, False)
        pair = PairAfterFK(hand, MATERIAL, grasp.fingers)
        qs = plan_starts(hand, grasp, rng, near=4, anywhere=4)
        for _, j, start, domain in kit.domains:  # θ1 at its sub domain's bounds, inside and outside the tolerance
            for bound in domain.sub or ():
                for ulps in (-3e-12, -1e-12, -5e-13, 0.0, 5e-13, 1e-12, 3e-12):
                    q = grasp.q.copy()
                    q[j] = start + bound + ulps
                    qs.append(q)
        for q in qs:
            s = float(rng.uniform(0.0, 1.0))
            com, targets = kit.at(s)
            step = steps.record(3, s, q, com, targets, "min-beta-change")
            frames = kit.frames(q)
            contacts, beta_error, in_domain = kit.measures(frames, com, q)
            assert step.q is q and step.com is com and dict(step.targets) == targets
            ref = {"q": q, "com": com, "targets": targets, "branch": dict.fromkeys(grasp.fingers)}
            ref.update(contacts=contacts, beta_error=beta_error, theta1_in_domain=in_domain, equilibrium=pair(frames))
            _same_record(step, ref)
            assert (step.index, step.fraction, step.redundancy) == (3, s, "min-beta-change")
            flags.update(in_domain.values())
    assert flags == {True, False}


def test_a_distal_angle_beyond_pi_is_left_to_the_exact_reduction(hand: go.Hand, starts: dict) -> None:
    """ω outside [−π, π] is reduced by graspopt.checks.reduce_angle (Python's): the kernel hands the step back."""
    grasp = starts["sphere"]
    kit = _kit(hand, grasp, go.Displacement(translation=(0.0, 0.0, 0.002)))
    com, targets = kit.at(0.5)
    sv = kit.solvers[0]
    angle = omega_keeping_beta(sv.axes_f, sv.base_f, targets["A"].tolist(), com.tolist(), 0.0, 1)
    kit.betas = [angle - 3.5, kit.betas[1]]  # finger A's ω: 3.5 rad
    steps = CompiledSteps(kit, go.resolve_contact(MATERIAL), PlanStep, True)
    out = np.zeros(steps.size)
    out[step_kernel.O_TARGETS : step_kernel.O_TARGETS + 6] = np.concatenate(steps.relative)
    status, finger, *_ = steps.kernel(steps.k, steps.tape, grasp.q, 0.5, True, out)
    assert (status, finger) == (step_kernel.NEEDS_PYTHON, 0)
    assert steps.step(1, 0.5, grasp.q) is None


def _plans(hand: go.Hand, starts: dict) -> list[tuple]:
    """(grasp, displacement, keyword arguments) of plans that meet every branch of the planner's loop."""
    rng = np.random.default_rng(2)
    cases = [
        (starts["sphere"], go.Displacement(translation=(0.0, 0.0, 0.010), rotation_vector=(0.0, 0.26, 0.0)), {}),
        (starts["cube"], go.Displacement(translation=(0.005, 0.0, 0.003)), {"steps": 7}),
        (starts["sphere"], go.Displacement(translation=(0.200, 0.0, 0.0)), {"steps": 40, "adaptive": False}),
        (starts["sphere"], go.Displacement(translation=(0.200, 0.0, 0.0)), {"steps": 40}),  # halves, min-β-change
        (starts["cube"], go.Displacement(translation=(0.0, 0.0, 0.3)), {"steps": 1, "adaptive": False}),
        (starts["cube"], go.Displacement(translation=(0.003, 0.0, 0.004)), {"steps": 4, "solver": "casadi"}),
    ]
    for i in range(16):
        grasp = starts["sphere" if i % 2 else "cube"]
        axis = grasp.contacts["B"] - grasp.contacts["A"]
        scale = (0.004, 0.01, 0.03)[i % 3]
        w = rng.uniform(-0.4, 0.4, 3) * scale / 0.01
        w -= (w @ axis) / (axis @ axis) * axis
        disp = go.Displacement(translation=rng.uniform(-scale, scale, 3), rotation_vector=w)
        cases.append((grasp, disp, {"steps": int(rng.integers(3, 16)), "adaptive": bool(i % 4)}))
    return cases


def _leaves(p) -> dict:  # noqa: ANN001
    out = {k: getattr(p, k) for k in ("status", "failed_step", "reason", "stopped_because", "failed_attempts")}
    out["fraction_reached"], out["n"] = p.fraction_reached, len(p.steps)
    return out


def test_plans_with_the_kernel_are_the_reference_plans(hand: go.Hand, starts: dict, monkeypatch) -> None:  # noqa: ANN001
    """Every plan, step and field with the kernel and without it: q, targets and text identical, FK-derived to 1e-12."""
    cases = _plans(hand, starts)
    compiled = [plan(hand, g, d, MATERIAL, **kw) for g, d, kw in cases]
    monkeypatch.setattr(CompiledSteps, "applies", staticmethod(lambda *_: False))
    reference = [plan(hand, g, d, MATERIAL, **kw) for g, d, kw in cases]
    kinds = set()
    for p, r in zip(compiled, reference, strict=True):
        assert _leaves(p) == _leaves(r)
        kinds.add(p.status)
        np.testing.assert_array_equal(p.q, r.q)
        if p.best_partial is not None or r.best_partial is not None:
            np.testing.assert_array_equal(p.best_partial, r.best_partial)
        for a, b in zip(p.steps, r.steps, strict=True):
            assert type(a) is not PlanStep or type(b) is PlanStep  # the reference's steps are plain
            assert (a.index, a.fraction, a.redundancy, dict(a.branch)) == (
                b.index,
                b.fraction,
                b.redundancy,
                dict(b.branch),
            )
            ref = {k: getattr(b, k) for k in ("q", "com", "targets", "contacts", "beta_error", "theta1_in_domain")}
            ref["branch"], ref["equilibrium"] = dict(b.branch), b.equilibrium
            _same_record(a, ref)
            assert repr(a) == repr(b)
    assert kinds >= {"ok", "failed", "equilibrium-lost"}, kinds
    assert any(s.redundancy == "min-beta-change" for p in compiled for s in p.steps)


def test_a_lazy_step_is_the_plain_record(hand: go.Hand, starts: dict) -> None:
    """Its fields are made once, on first read, of the record's types and values, in any order."""
    p = plan(hand, starts["sphere"], go.Displacement(translation=(0.0, 0.001, 0.004)), MATERIAL, steps=3)
    step = p.steps[1]
    assert type(step) is not PlanStep and isinstance(step, PlanStep)
    assert step.contacts is step.contacts and step.equilibrium is step.equilibrium  # made once
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        step.nothing  # noqa: B018
    with pytest.raises(AttributeError):
        step.q = step.q  # frozen, as the record
    plain = plan(hand, starts["sphere"], go.Displacement(translation=(0.0, 0.001, 0.004)), MATERIAL, steps=3)
    fresh = plain.steps[1]  # its fields made in another order
    for name in PlanStep.__dataclass_fields__:
        a, b = getattr(fresh, name), getattr(step, name)
        assert type(a) is type(b), name
        if name == "equilibrium":
            _same_equilibrium(a, b)
        elif isinstance(a, np.ndarray):
            np.testing.assert_array_equal(a, b)
        elif name in ("targets", "contacts"):
            assert a.keys() == b.keys() and all(np.array_equal(a[f], b[f]) for f in a)
            assert all(v.flags.writeable and v.base is None for v in a.values())  # fresh arrays, as the record's
        else:
            assert a == b, name
    assert isinstance(step.q, np.ndarray) and step.q.shape == (hand.nq,)
    assert math.isfinite(step.max_contact_error) and step.equilibrium.as_json()["holding_lines"]
    assert step.q.base is step._out and step._out[O_Q:].tobytes() == step.q.tobytes()  # noqa: SLF001
