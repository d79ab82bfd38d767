"""graspopt.solvers.nlp (the step NLP), graspopt.solvers.crossval and their studies.

Independent paths: the closed form (nearest branch), Pinocchio forward kinematics
(``Hand.contact_points``, ``distal_direction``, ``pad_normal``), ``graspopt.model.grasp.beta`` and
the 16-line test of ``graspopt.contact.cones``.
"""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys
from pathlib import Path

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from graspopt.contact.cones import pair_equilibrium
from graspopt.contact.frames import ContactFrame
from graspopt.contact.materials import resolve_contact
from graspopt.errors import FrameNotFound, InvalidInput, SolverFailed, UnsupportedFingerStructure
from graspopt.model.grasp import beta, distal_angle_keeping_beta
from graspopt.model.objects import Cube, Displacement, GraspedObject, Sphere
from graspopt.planning.planner import default_steps
from graspopt.planning.start import initial_grasp
from graspopt.planning.tasks import TASKS
from graspopt.solvers.closed_form import closed_form
from graspopt.solvers.crossval import AGREEMENT_GOAL, cross_validate
from graspopt.solvers.nlp import FingerProblem, StepProblem

REPO = Path(__file__).resolve().parents[2]
SOLVERS = ("ipopt", "sqp")
TOL = 1e-9  # [m] and [rad]: what a successful step must meet, checked by Pinocchio


@pytest.fixture(scope="module")
def contact():
    return resolve_contact("dragon-skin-30")


@pytest.fixture(scope="module")
def start(proto):
    return initial_grasp(proto)


@pytest.fixture(scope="module")
def problems(proto, start, contact):
    return {s: StepProblem(proto, start, contact, solver=s, equilibrium="initial-lines") for s in SOLVERS}


def _unit(v):
    return v / np.linalg.norm(v)


def _one_finger_grasp(hand, finger, q, direction=None):
    """A grasp of one finger: a 70 mm sphere touching its pad at q, COM along ``direction``."""
    c = hand.contact_points(q)[finger]
    n = hand.pad_normal(finger, q)
    com = c + 0.035 * (n if direction is None else _unit(direction))
    return initial_grasp(hand, Sphere(com=com), q=q, fingers=[finger])


def _check_step(hand, q, targets, com, betas):
    for f, t in targets.items():
        assert np.linalg.norm(hand.contact_points(q)[f] - t) <= TOL
        assert abs(math.remainder(beta(hand, f, q, com) - betas[f], 2 * math.pi)) <= TOL


# ------------------------------------------------------------------ against the closed form
@pytest.mark.parametrize("solver", SOLVERS)
def test_nlp_matches_the_nearest_closed_form_branch_on_seeded_steps(proto, allegro, solver):
    for hand, fingers, n in ((proto, ["A", "B"], 10), (allegro, ["index"], 10)):
        cv = cross_validate(hand, fingers, n, seed=7, solver=solver)
        s = cv.summary
        assert s.n_steps == n * len(fingers)
        assert s.n_both >= 0.9 * s.n_steps
        assert s.max_joint_diff_rad <= AGREEMENT_GOAL
        assert s.goal_met
        for sample in cv.samples:
            if sample.nlp_ok:  # independent check of the NLP's answer by Pinocchio FK
                q = hand.neutral()
                q[list(hand.finger(sample.finger).q_indices)] = sample.nlp_q
                _check_step(hand, q, {sample.finger: sample.target}, sample.com, {sample.finger: sample.beta})


@pytest.mark.parametrize("solver", SOLVERS)
def test_paper_task_steps_meet_targets_keep_beta_and_equal_the_closed_form(proto, start, problems, solver):
    p = problems[solver]
    disp = TASKS["d"].displacement
    k = default_steps(disp)
    q = start.q.copy()
    p.reset()
    for i in range(1, k + 1):
        d = disp.fraction(i / k)
        targets = {f: d.apply(start.contacts[f], start.com) for f in start.fingers}
        com = start.com + d.translation
        r = p.solve(targets, com, q, strict=True)
        assert r.success and r.starts == 1 and not r.violated
        _check_step(proto, r.q, targets, com, start.betas)
        assert all(v >= 0 for name, v in r.values.items() if name.startswith("cone"))
        for f in start.fingers:
            omega = distal_angle_keeping_beta(proto, f, targets[f], com, start.betas[f])
            sol = closed_form(proto, f, targets[f], omega, q_near=q).solution
            assert np.max(np.abs(r.q[list(proto.finger(f).q_indices)] - sol.q)) <= AGREEMENT_GOAL
        q = r.q


@pytest.mark.parametrize("solver", SOLVERS)
def test_restarts_find_the_nearest_branch_near_the_elbow_fold(proto, contact, solver):
    """Previous configurations with the elbow almost straight (|θ3| <= 0.01 rad): the
    single-start NLP lands on the far branch often; with restarts it matches the closed form."""
    f = "A"
    idx = list(proto.finger(f).q_indices)
    pf = proto.paper_finger(f)
    g = _one_finger_grasp(proto, f, proto.neutral())
    found = {}
    for restart in (False, True):
        prob = StepProblem(proto, g, contact, solver=solver, restart=restart)
        rng = np.random.default_rng(11)
        bad = n = 0
        while n < 25:
            q1 = proto.neutral()
            q1[idx] = [rng.uniform(-0.5, 0.5), rng.uniform(0, 1), rng.uniform(-0.01, 0.01), rng.uniform(-1.5, -0.3)]
            c1 = proto.contact_points(q1)[f]
            m1 = c1 + 0.035 * _unit(proto.pad_normal(f, q1) + 0.5 * rng.standard_normal(3))
            b1 = beta(proto, f, q1, m1)
            step = Displacement.from_axis_angle(
                rng.standard_normal(3),
                math.radians(rng.uniform(0, 1)),
                0.001 * rng.uniform() * _unit(rng.standard_normal(3)),
            )
            c2, m2 = step.apply(c1, m1), m1 + step.translation
            t1 = q1[idx[0]]
            e_x = math.cos(t1) * (pf.base_rotation @ pf.e_x) + math.sin(t1) * (pf.base_rotation @ pf.e_y)
            reach = 1 if (c2 - pf.base_translation) @ e_x >= 0 else -1
            omega = distal_angle_keeping_beta(proto, f, c2, m2, b1, reach)
            try:
                cf = closed_form(proto, f, c2, omega, q_near=q1).solution.q
            except Exception:  # noqa: BLE001 - unreachable or out of limits: not a comparable step
                continue
            n += 1
            r = prob.solve({f: c2}, m2, q1, betas={f: b1})
            bad += not r.success or float(np.max(np.abs(r.q[idx] - cf))) > AGREEMENT_GOAL
        found[restart] = bad
    assert found[True] == 0
    assert found[False] >= 3  # the test can tell: one start is not enough near a fold


# ------------------------------------------------------------------ constraint values
def test_beta_residual_is_the_wrapped_beta_error_for_paper_fingers_and_the_thumb(proto, allegro, contact):
    rng = np.random.default_rng(3)
    for hand, f in ((proto, "A"), (allegro, "index"), (allegro, "thumb")):
        idx = list(hand.finger(f).q_indices)
        g = _one_finger_grasp(hand, f, hand.neutral())
        prob = StepProblem(hand, g, contact)
        for _ in range(20):
            q = hand.neutral()
            q[idx] = rng.uniform(hand.lower[idx], hand.upper[idx])
            c = hand.contact_points(q)[f]
            com = c + rng.uniform(0.02, 0.05) * _unit(rng.standard_normal(3))
            b1 = rng.uniform(-math.pi, math.pi)
            r = prob.evaluate(q, {f: c}, com, betas={f: b1})
            want = math.remainder(beta(hand, f, q, com) - b1, 2 * math.pi)
            assert r.values[f"beta[{f}]"] == pytest.approx(want, abs=1e-12)
            # the same number from the bare equality and the half-plane of the brief
            d, n, u = hand.distal_direction(f, q), hand.pad_normal(f, q), com - c
            eq = math.sin(b1) * (d @ u) + math.cos(b1) * (n @ u)
            half = math.cos(b1) * (d @ u) - math.sin(b1) * (n @ u)
            assert math.atan2(-eq, half) == pytest.approx(want, abs=1e-12)
            # β1 + π satisfies the bare equality but is no root of the atan2 form
            r_pi = prob.evaluate(q, {f: c}, com, betas={f: beta(hand, f, q, com) + math.pi})
            assert abs(r_pi.values[f"beta[{f}]"]) == pytest.approx(math.pi, abs=1e-9)
            assert "beta[" + f + "]" in r_pi.violated


def test_position_and_cone_values_match_fk_and_the_cones_module(proto, start, contact, problems):
    rng = np.random.default_rng(5)
    prob = problems["ipopt"]
    lam = contact.friction_angle
    for _ in range(10):
        q = start.q + rng.uniform(-0.05, 0.05, proto.nq)
        targets = {f: start.contacts[f] + rng.uniform(-1e-3, 1e-3, 3) for f in start.fingers}
        r = prob.evaluate(q, targets, start.com)
        fk = proto.contact_points(q)
        for f in start.fingers:
            assert r.values[f"position[{f}]"] == pytest.approx(np.linalg.norm(fk[f] - targets[f]), abs=1e-15)
        frames = [ContactFrame(fk[f], proto.pad_normal(f, q), proto.distal_direction(f, q)) for f in ("A", "B")]
        eq = pair_equilibrium(*frames, contact.friction_coefficient, contact.clearance_radius)
        for k in range(16):
            assert r.values[f"cone[A-B:{k}]@A"] == pytest.approx(lam - eq.angle_a[k], abs=1e-12)
            assert r.values[f"cone[A-B:{k}]@B"] == pytest.approx(lam - eq.angle_b[k], abs=1e-12)
        for j, name in enumerate(proto.joint_names):
            assert r.values[f"limit[{name}]"] == pytest.approx(min(q[j] - proto.lower[j], proto.upper[j] - q[j]))


# ------------------------------------------------------------------ cones
@pytest.mark.parametrize("solver", SOLVERS)
def test_cone_lines_are_the_holding_lines_and_a_too_narrow_cone_names_them(proto, start, contact, problems, solver):
    frames = [
        ContactFrame(start.contacts[f], proto.pad_normal(f, start.q), proto.distal_direction(f, start.q))
        for f in ("A", "B")
    ]
    eq = pair_equilibrium(*frames, contact.friction_coefficient, contact.clearance_radius)
    p = problems[solver]
    assert [ln.line for ln in p.cone_lines] == list(np.flatnonzero(eq.holding))
    lam = math.radians(5.0)  # below the diagonal lines' 5.3° at the paper's start
    too_wide = {k for k in range(16) if max(eq.angle_a[k], eq.angle_b[k]) > lam}
    assert too_wide  # the test has something to find
    r = p.solve(dict(start.contacts), start.com, start.q, friction_angle=lam)
    assert not r.success
    cones = {name for name in r.violated if name.startswith("cone")}
    assert {int(name.split(":")[1].split("]")[0]) for name in cones} == too_wide
    assert not any(np.isnan(r.constraint_values)) and np.isfinite(r.q).all()
    with pytest.raises(SolverFailed, match="cone") as info:
        r.raise_for_status()
    assert info.value.result is r and set(info.value.violated) == set(r.violated)


@pytest.mark.parametrize("solver", SOLVERS)
def test_cones_become_active_when_beta_is_free(proto, start, contact, solver):
    """Without the β equalities the cones bound the redundancy: the cone-free optimum leaves a
    narrow cone, the constrained one stops on its edge."""
    lam = math.radians(5.35)  # just above the widest initial line angle (5.30°)
    free = StepProblem(proto, start, contact, solver=solver, fix_beta=False, cones=False)
    bound = StepProblem(proto, start, contact, solver=solver, fix_beta=False, equilibrium="initial-lines")
    for disp in (Displacement(rotation_vector=(0, math.radians(2), 0)), Displacement(translation=(0.002, 0, 0))):
        targets = {f: disp.apply(start.contacts[f], start.com) for f in start.fingers}
        com = start.com + disp.translation
        rf = free.solve(targets, com, start.q, strict=True)
        at_free = bound.evaluate(rf.q, targets, com, q_prev=start.q, friction_angle=lam)
        assert min(v for k, v in at_free.values.items() if k.startswith("cone")) < -1e-4
        rb = bound.solve(targets, com, start.q, friction_angle=lam, strict=True)
        cone_min = min(v for k, v in rb.values.items() if k.startswith("cone"))
        assert -TOL <= cone_min <= 1e-7  # active
        assert rb.objective > rf.objective
        for f in start.fingers:
            assert np.linalg.norm(proto.contact_points(rb.q)[f] - targets[f]) <= TOL


# ------------------------------------------------------------------ the thumb
@pytest.mark.parametrize("solver", SOLVERS)
def test_the_allegro_thumb_is_solved_by_the_nlp(allegro, contact, solver):
    f = "thumb"
    with pytest.raises(UnsupportedFingerStructure):
        closed_form(allegro, f, np.zeros(3), 0.0)
    idx = list(allegro.finger(f).q_indices)
    rng = np.random.default_rng(2)
    lo, hi = allegro.lower[idx], allegro.upper[idx]
    model, data = allegro.model, allegro.model.createData()
    fid = allegro.finger(f).contact_frame_id
    for _ in range(5):
        q1 = allegro.neutral()
        q1[idx] = rng.uniform(lo + 0.15 * (hi - lo), hi - 0.15 * (hi - lo))
        n1, d1 = allegro.pad_normal(f, q1), allegro.distal_direction(f, q1)
        g = _one_finger_grasp(allegro, f, q1, n1 + 0.4 * d1 + 0.3 * np.cross(d1, n1))
        # A known configuration q2 near q1; the COM follows the distal link, so β(q2) = β1.
        q2 = q1.copy()
        q2[idx] += rng.uniform(-0.03, 0.03, 4)
        pin.framesForwardKinematics(model, data, q1)
        r1, c1 = data.oMf[fid].rotation.copy(), data.oMf[fid].translation.copy()
        pin.framesForwardKinematics(model, data, q2)
        r2, c2 = data.oMf[fid].rotation.copy(), data.oMf[fid].translation.copy()
        com2 = c2 + r2 @ r1.T @ (g.com - c1)
        assert beta(allegro, f, q2, com2) == pytest.approx(g.betas[f], abs=1e-12)
        res = StepProblem(allegro, g, contact, solver=solver).solve({f: c2}, com2, q1, strict=True)
        _check_step(allegro, res.q, {f: c2}, com2, g.betas)
        assert np.max(np.abs(res.q - q2)) <= 1e-8  # the known configuration is the nearest


# ------------------------------------------------------------------ failures are results
@pytest.mark.parametrize("solver", SOLVERS)
def test_unreachable_target_is_a_failure_result_and_strict_raises(start, problems, solver):
    p = problems[solver]
    targets = dict(start.contacts)
    targets["A"] = start.contacts["A"] + np.array([0.0, 0.0, 0.5])  # half a metre up: out of reach
    r = p.solve(targets, start.com, start.q)
    assert not r.success
    assert "position[A]" in r.violated and "position[A]" in r.message
    assert r.residuals["position[A]"] > 0.1
    assert np.isfinite(r.q).all() and not np.isnan(r.constraint_values).any() and not math.isnan(r.objective)
    assert r.constraint_names == tuple(r.residuals)
    with pytest.raises(SolverFailed, match="position\\[A\\]"):
        p.solve(targets, start.com, start.q, strict=True)
    with pytest.raises(SolverFailed) as info:
        r.raise_for_status()
    assert info.value.status == r.status
    ok = p.solve(dict(start.contacts), start.com, start.q)
    assert ok.success and ok.raise_for_status() is ok and ok.max_residual <= TOL
    assert ok.q.flags.writeable is False


def test_theta1_bounds_narrow_the_first_joint(proto, start, problems):
    p = problems["ipopt"]
    disp = Displacement(rotation_vector=(0, 0, math.radians(1)))  # turns θ1 of both fingers
    targets = {f: disp.apply(start.contacts[f], start.com) for f in start.fingers}
    free = p.solve(targets, start.com, start.q, strict=True)
    theta_a = free.q[0]
    assert abs(theta_a - start.q[0]) > 1e-3
    ok = p.solve(targets, start.com, start.q, theta1_bounds={"A": (theta_a - 0.1, theta_a + 0.1)}, strict=True)
    assert "theta1[A]" in ok.constraint_names and ok.values["theta1[A]"] == pytest.approx(0.1, abs=1e-6)
    lo, hi = sorted((start.q[0], start.q[0] - 0.5 * (theta_a - start.q[0])))
    r = p.solve(targets, start.com, start.q, theta1_bounds={"A": (lo, hi)})  # excludes the needed θ1
    assert not r.success and r.violated
    assert lo - TOL <= r.q[0] <= hi + TOL
    empty = p.solve(targets, start.com, start.q, theta1_bounds={"A": (2.0, 3.0)})
    assert empty.status == "empty_bounds" and "A_joint1" in empty.message and not empty.success
    with pytest.raises(InvalidInput, match="lower <= upper"):
        p.solve(targets, start.com, start.q, theta1_bounds={"A": (0.2, 0.1)})


class _Raising:
    def call(self, args):
        raise RuntimeError("Error in Function::call for 'graspopt_step' [IpoptInterface]\n nlp_g failed: NaN detected")


class _NaN:
    def __init__(self, nx, ng):
        self.nx, self.ng = nx, ng

    def call(self, args):
        return [
            ca.DM.nan(self.nx, 1),
            ca.DM(0),
            ca.DM.zeros(self.ng, 1),
            ca.DM.zeros(self.nx, 1),
            ca.DM.zeros(self.ng, 1),
            ca.DM(0),
        ]

    def stats(self):
        return {"return_status": "Solve_Succeeded", "success": True, "iter_count": 2}


def test_casadi_errors_and_nan_iterates_become_failures(proto, start, contact):
    p = StepProblem(proto, start, contact, newton=False)  # the solver's failures, not Newton's fast path
    p._nlpsol = p._robust = _Raising()
    r = p.solve(dict(start.contacts), start.com, start.q)
    assert r.status == "casadi_error" and "NaN detected" in r.message and not r.success
    assert np.array_equal(r.q, start.q)
    with pytest.raises(SolverFailed, match="casadi_error"):
        p.solve(dict(start.contacts), start.com, start.q, strict=True)
    p._nlpsol = p._robust = _NaN(len(p.q_indices), p.n_constraints)
    r = p.solve(dict(start.contacts), start.com, start.q)
    assert r.status == "non_finite_iterate" and not r.success and np.array_equal(r.q, start.q)
    assert np.isfinite(r.q).all()


@dataclasses.dataclass(frozen=True, kw_only=True)
class _Ellipsoid(GraspedObject):
    """A user-defined object kind the finger problem does not know (neither sphere nor cube)."""

    half_width: float = 0.035
    label: str = "ellipsoid"

    def surface_distance(self, points: object) -> np.ndarray:
        return np.linalg.norm(np.asarray(points, dtype=float) - self.com, axis=-1) - self.half_width


def test_bad_inputs_raise_with_a_message(proto, start, contact, problems):
    p = problems["sqp"]
    t = dict(start.contacts)
    with pytest.raises(InvalidInput, match="missing finger"):
        p.solve({"A": t["A"]}, start.com, start.q)
    with pytest.raises(InvalidInput, match="unknown finger"):
        p.solve({**t, "C": t["A"]}, start.com, start.q)
    with pytest.raises(InvalidInput, match="com: expected 3 finite"):
        p.solve(t, [0.0, np.nan, 0.1], start.q)
    with pytest.raises(InvalidInput, match="targets\\['A'\\]"):
        p.solve({**t, "A": [0.0, 0.1]}, start.com, start.q)
    with pytest.raises(InvalidInput, match="q: expected shape"):
        p.solve(t, start.com, start.q[:4])
    with pytest.raises(InvalidInput, match="friction_angle"):
        p.solve(t, start.com, start.q, friction_angle=2.0)
    with pytest.raises(InvalidInput, match="betas\\['A'\\]"):
        p.solve(t, start.com, start.q, betas={"A": math.inf})
    with pytest.raises(InvalidInput, match="solver: expected one of ipopt, sqp"):
        StepProblem(proto, start, contact, solver="newton")
    with pytest.raises(InvalidInput, match="qpsol: expected one of"):
        StepProblem(proto, start, contact, solver="sqp", qpsol="gurobi")
    with pytest.raises(InvalidInput, match="tolerance"):
        StepProblem(proto, start, contact, tolerance=-1.0)
    with pytest.raises(InvalidInput, match="unknown joint 'A_joint9'"):
        StepProblem(proto, start, contact, weights={"A_joint9": 1.0})
    with pytest.raises(InvalidInput, match="grasp: expected"):
        StepProblem(proto, start.q, contact)
    with pytest.raises(InvalidInput, match="SoftContact"):
        StepProblem(proto, start, "dragon-skin-30")
    with pytest.raises(FrameNotFound, match="finger 'C'"):
        FingerProblem(proto, start, "C")
    with pytest.raises(InvalidInput, match="Sphere or a Cube"):
        FingerProblem(proto, dataclasses.replace(start, obj=_Ellipsoid(com=start.com)), "A")
    one = _one_finger_grasp(proto, "A", start.q)
    with pytest.raises(InvalidInput, match="'B' is not grasping"):
        FingerProblem(proto, one, "B")


# ------------------------------------------------------------------ the θ1 continuation problem
@pytest.mark.parametrize("solver", SOLVERS)
def test_finger_problem_slides_the_contact_on_the_sphere_and_the_cube(proto, solver):
    for obj in (Sphere(), Cube()):
        g = initial_grasp(proto, obj)
        fp = FingerProblem(proto, g, "A", solver=solver)
        q = g.q.copy()
        for k in range(1, 11):  # θ1 from 0 to 20°, warm-started along θ1
            theta1 = g.q[0] + math.radians(2 * k)
            r = fp.solve(theta1, q, strict=True)
            q = r.q
            c = proto.contact_points(q)["A"]
            assert abs(float(g.obj.surface_distance(c))) <= TOL
            assert abs(math.remainder(beta(proto, "A", q, g.com) - g.betas["A"], 2 * math.pi)) <= TOL
            assert q[0] == pytest.approx(theta1, abs=1e-12)
            assert np.array_equal(q[4:], g.q[4:])  # finger B untouched
        assert np.linalg.norm(c - g.contacts["A"]) > 0.01  # the contact did slide
        if isinstance(obj, Cube):
            assert fp.face == (0, -1) and c[0] == pytest.approx(g.com[0] - 0.035, abs=TOL)
    out = fp.solve(2.0, g.q)  # beyond A_joint1's limit (1.047 rad)
    assert out.status == "theta1_outside_limits" and "A_joint1" in out.message and not out.success
    sphere = initial_grasp(proto, Sphere())
    beyond = FingerProblem(proto, sphere, "A", solver=solver).solve(math.radians(40), sphere.q)
    assert not beyond.success and np.isfinite(beyond.q).all()  # the finger plane misses the sphere


# ------------------------------------------------------------------ studies
def _last_json(cmd):
    out = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:] + out.stdout[-2000:]
    return json.loads(out.stdout.strip().splitlines()[-1]), out.stdout


def test_crossval_study_smoke(tmp_path):
    summary, text = _last_json([sys.executable, "studies/crossval.py", "--n", "3", "--out", str(tmp_path), "--json"])
    assert set(summary) == {"prototype", "allegro-right"}
    for s in summary.values():
        for key in ("max_joint_diff_rad", "median_joint_diff_rad", "success_rate_nlp", "success_rate_closed_form"):
            assert isinstance(s[key], float)
        assert s["max_joint_diff_rad"] <= AGREEMENT_GOAL
    assert (tmp_path / "crossval.csv").read_text().count("\n") == 1 + 3 * 5
    assert "| hand:finger |" in (tmp_path / "crossval.md").read_text() and "| hand:finger |" in text


def test_bench_nlp_study_smoke():
    summary, _ = _last_json([sys.executable, "studies/bench_nlp.py", "--n", "1", "--repeat", "1", "--json"])
    for key in (
        "sqp_warm_median_ms",
        "sqp_cold_median_ms",
        "ipopt_warm_median_ms",
        "ipopt_cold_median_ms",
        "closed_form_us",
        "iterative_ik_ms",
    ):
        assert summary[key] > 0
    assert summary["max_joint_diff_rad"] <= 1e-8


def test_iterations_of_a_problem_ipopt_refuses_before_iterating_is_zero() -> None:
    # An overconstrained NLP (three equalities on one variable): IPOPT returns
    # Not_Enough_Degrees_Of_Freedom without iterating, and CasADi's iter_count is unset memory.
    from graspopt.solvers.nlp.program import iterations_of

    x = ca.SX.sym("x", 1)
    options = {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes"}
    solver = ca.nlpsol("s", "ipopt", {"x": x, "f": x**2, "g": ca.vertcat(x, x - 1, 2 * x)}, options)
    solver(x0=0, lbg=0, ubg=0)
    stats = solver.stats()
    assert stats["return_status"] == "Not_Enough_Degrees_Of_Freedom"
    assert iterations_of(stats) == 0
    assert iterations_of({"return_status": "Solve_Succeeded", "iter_count": 7}) == 7


def test_a_problems_weights_are_the_given_ones_and_one_elsewhere(proto, start, contact) -> None:  # noqa: ANN001
    names = StepProblem(proto, start, contact).joint_names
    w = StepProblem(proto, start, contact, weights={names[1]: 2.5}).weights
    assert list(w) == list(names)
    assert w == {n: 2.5 if n == names[1] else 1.0 for n in names}
