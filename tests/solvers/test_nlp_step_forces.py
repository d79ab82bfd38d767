"""The CasADi step of three fingers or more: the n-finger force rows against equilibrium().

Independent paths: :func:`graspopt.equilibrium` with the grasp's fingers (the n-finger model's
branch and bound over every corner choice, :mod:`graspopt.contact.wrench`) and Pinocchio FK
written here. The grasps are fixed fixtures where no pair of fingers holds on its own but the
set does (found by ``synthesize_grasp`` at seed 0: the Allegro's index, ring and thumb on a
60 mm sphere; the TriFinger's three fingers with ``min_margin`` 3°); the code before the force
rows refused to plan the motions planned here (/work/notes/setstep.md).
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import graspopt as go
from graspopt.contact.materials import resolve_contact
from graspopt.errors import InvalidInput
from graspopt.model.grasp import grasp_from_configuration
from graspopt.solvers.nlp import StepProblem
from graspopt.solvers.nlp.forces import GUARD

MATERIAL = "ecoflex-00-30"
CONTACT = resolve_contact(MATERIAL)
DATA = Path(__file__).resolve().parents[1] / "data"
TOL = 1e-6  # [rad] the NLP's margin (IPOPT, tol 1e-12) against equilibrium()'s (exact to 1e-9)

# synthesize_grasp(allegro-right, Sphere(60 mm), ecoflex-00-30, fingers=(index, ring, thumb), seed=0)
ALLEGRO_Q = [
    -0.29690152412969534, 0.9958460624427492, 0.7582236815129202, 0.14042012995985406,
    1.1305840376353282, 0.7019577704433895, 0.8363863852753812, 0.11978660880038038,
    0.0, 0.0, 0.0, 0.0,
    0.33141115623209666, 1.159686047500026, 0.5438667111585158, 0.05371625376884107,
]  # fmt: skip
ALLEGRO_COM = [0.10206910235061695, 0.004292472003682544, 0.0032324600228646285]
# synthesize_grasp(TriFinger Pro, Sphere(60 mm), ..., fingers=(f0, f120, f240), seed=0, min_margin=3°)
TRI_Q = [
    0.4085198250930495, 0.366502779893193, -0.9956658274897954,
    0.218369672564591, 0.3650269931961682, -0.9955844373158841,
    0.3126461655004511, 0.54743307800794, -1.022028710476002,
]  # fmt: skip
TRI_COM = [-0.02752495075953676, -0.015658043732636035, 0.004604644660055664]


@pytest.fixture(scope="module")
def set_grasp(allegro) -> go.Grasp:
    """The Allegro's index, ring and thumb: the set holds (0.72°), no pair does."""
    obj = go.Sphere(diameter=0.060, com=ALLEGRO_COM)
    return grasp_from_configuration(allegro, obj, np.array(ALLEGRO_Q), ("index", "ring", "thumb"))


@pytest.fixture(scope="module")
def trifinger() -> tuple[go.Hand, go.Grasp]:
    hand = go.load_hand(
        DATA / "trifinger_pro" / "trifingerpro.urdf", tips={f"f{k}": f"finger_tip_link_{k}" for k in (0, 120, 240)}
    )
    obj = go.Sphere(diameter=0.060, com=TRI_COM)
    return hand, grasp_from_configuration(hand, obj, np.array(TRI_Q), ("f0", "f120", "f240"))


def _pair_margins(hand, q, fingers):
    return [float(go.equilibrium(hand, q, MATERIAL, fingers=p).margin) for p in itertools.combinations(fingers, 2)]


def _step(grasp, rng, size):
    """A seeded displacement of at most ``size`` m / ``size`` rad per axis: (targets, com)."""
    disp = go.Displacement(translation=rng.uniform(-size, size, 3), rotation_vector=rng.uniform(-size, size, 3))
    targets = {f: disp.apply(grasp.contacts[f], grasp.com) for f in grasp.fingers}
    return targets, grasp.com + disp.translation


def _fk_contacts(hand, q):
    data = hand.model.createData()
    pin.framesForwardKinematics(hand.model, data, q)
    return {f.name: data.oMf[f.contact_frame_id].translation.copy() for f in hand.fingers}


def _eq(hand, grasp, q, com, wrench=None):
    return go.equilibrium(hand, q, MATERIAL, fingers=grasp.fingers, wrench=wrench, obj=grasp.obj.moved_to(com))


def test_the_fixtures_hold_only_as_sets(allegro, set_grasp, trifinger):
    for hand, grasp in ((allegro, set_grasp), trifinger):
        assert go.equilibrium(hand, grasp.q, MATERIAL, fingers=grasp.fingers).holds
        assert max(_pair_margins(hand, grasp.q, grasp.fingers)) < 0.0


def test_nlp_margin_bounds_equilibriums_and_meets_it_at_its_corners(allegro, set_grasp):
    """Seeded steps: s <= equilibrium() margin (+TOL); at the certificate's corners s = its margin."""
    prob = StepProblem(allegro, set_grasp, CONTACT)  # fixed β, four joints a finger: q fixed by the equalities
    rng = np.random.default_rng(7)
    checked = 0
    for _ in range(5):
        targets, com = _step(set_grasp, rng, 0.0015)
        res = prob.solve(targets, com, set_grasp.q)
        if not res.success:
            continue
        eq = _eq(allegro, set_grasp, res.q, com)
        assert eq.holds
        assert res.aux[-1] <= float(eq.margin) + TOL
        assert res.values["equilibrium"] == pytest.approx(res.aux[-1] - GUARD, abs=1e-12)  # min_margin 0
        fk = _fk_contacts(allegro, res.q)
        assert max(np.linalg.norm(fk[f] - targets[f]) for f in set_grasp.fingers) <= 1e-9
        best = prob.solve(targets, com, set_grasp.q, corners=eq.wrench.corners)
        assert best.success
        np.testing.assert_allclose(best.q, res.q, atol=1e-9)
        assert best.aux[-1] == pytest.approx(float(eq.margin), abs=TOL)
        checked += 1
    assert checked >= 3


def test_verdicts_agree_with_equilibrium_on_seeded_steps(allegro, set_grasp):
    """A step holds iff equilibrium() at its fixed-β joints keeps the margin asked for.

    The joints come from the same step without equilibrium rows (``cones=False``); the verdict
    from equilibrium() there. ``min_margin`` 0.5° sits below the grasp's 0.72°, so seeded steps
    of up to 2 mm / 2° fall on both sides.
    """
    mm = math.radians(0.5)
    prob = StepProblem(allegro, set_grasp, CONTACT, min_margin=mm)
    free = StepProblem(allegro, set_grasp, CONTACT, cones=False)
    rng = np.random.default_rng(3)
    verdicts = []
    for _ in range(8):
        targets, com = _step(set_grasp, rng, 0.002)
        joints = free.solve(targets, com, set_grasp.q)
        if not joints.success:
            continue
        margin = float(_eq(allegro, set_grasp, joints.q, com).margin)
        if abs(margin - (mm + GUARD)) < 1e-5:
            continue  # on the boundary: either verdict is right
        res = prob.solve(targets, com, set_grasp.q)
        assert res.success == (margin > mm + GUARD), (margin, res.message)
        if res.success:
            np.testing.assert_allclose(res.q, joints.q, atol=1e-9)
        verdicts.append(res.success)
    assert True in verdicts and False in verdicts


def test_a_set_only_grasp_plans_the_motion_the_pairs_row_refused(allegro, set_grasp):
    """−x 5 mm: the pairs' some-line row stopped at 70 % (no pair held there); every step is checked here."""
    disp = go.Displacement(translation=[-0.005, 0.0, 0.0])
    plan = go.plan(allegro, set_grasp, disp, MATERIAL, solver="casadi")
    assert plan.ok, plan.reason
    no_pair = 0
    for s in plan.steps:
        step = disp.fraction(s.fraction)
        fk = _fk_contacts(allegro, s.q)
        for f in set_grasp.fingers:
            assert np.linalg.norm(fk[f] - step.apply(set_grasp.contacts[f], set_grasp.com)) <= 1e-6
        assert np.all((s.q >= allegro.lower - 1e-9) & (s.q <= allegro.upper + 1e-9))
        assert go.equilibrium(allegro, s.q, MATERIAL, fingers=set_grasp.fingers).holds
        no_pair += max(_pair_margins(allegro, s.q, set_grasp.fingers)) < 0.0
    assert no_pair >= 1


def test_a_set_only_tripod_plans_against_gravity(trifinger):
    """TriFinger (three joints a finger: min-β-change): +z 2 mm with the weight; the first step was refused before."""
    hand, grasp = trifinger
    disp = go.Displacement(translation=[0.0, 0.0, 0.002])
    plan = go.plan(hand, grasp, disp, MATERIAL, wrench="gravity")
    assert plan.ok, plan.reason
    for s in plan.steps:
        fk = _fk_contacts(hand, s.q)
        step = disp.fraction(s.fraction)
        for f in grasp.fingers:
            assert np.linalg.norm(fk[f] - step.apply(grasp.contacts[f], grasp.com)) <= 1e-6
        assert _eq(hand, grasp, s.q, s.com, "gravity").holds
        assert max(_pair_margins(hand, s.q, grasp.fingers)) < 0.0


def test_loaded_nlp_margin_bounds_equilibriums(trifinger):
    hand, grasp = trifinger
    prob = StepProblem(hand, grasp, CONTACT, redundancy="min-beta-change", wrench="gravity", restart=False)
    rng = np.random.default_rng(11)
    solved = 0
    for _ in range(3):
        targets, com = _step(grasp, rng, 0.001)
        res = prob.solve(targets, com, grasp.q)
        if not res.violated:
            eq = _eq(hand, grasp, res.q, com, "gravity")
            assert eq.holds and res.aux[-1] <= float(eq.margin) + TOL
            solved += 1
    assert solved >= 2


def test_evaluate_solves_the_forces_at_the_given_joints(allegro, set_grasp):
    prob = StepProblem(allegro, set_grasp, CONTACT)
    res = prob.evaluate(set_grasp.q, dict(set_grasp.contacts), set_grasp.com)
    assert res.success
    np.testing.assert_array_equal(res.q, set_grasp.q)
    # the initial corners are equilibrium()'s at the grasp: the margin is met exactly
    assert res.aux[-1] == pytest.approx(
        float(go.equilibrium(allegro, set_grasp.q, MATERIAL, fingers=set_grasp.fingers).margin), abs=TOL
    )


def test_corners_and_wrench_errors_are_named(allegro, set_grasp, proto):
    prob = StepProblem(allegro, set_grasp, CONTACT)
    targets = dict(set_grasp.contacts)
    for bad in ([0, 1], [0, 1, 4], [0.5, 1, 2], "abc"):
        with pytest.raises(InvalidInput, match="corners"):
            prob.solve(targets, set_grasp.com, set_grasp.q, corners=bad)
    pair = go.initial_grasp(proto, go.Sphere(), material=MATERIAL)
    pair_prob = StepProblem(proto, pair, CONTACT)
    with pytest.raises(InvalidInput, match="three fingers or more"):
        pair_prob.solve(dict(pair.contacts), pair.com, pair.q, corners=[0, 1])
    with pytest.raises(InvalidInput, match="wrench"):
        StepProblem(allegro, set_grasp, CONTACT, wrench="wind")
    with pytest.raises(InvalidInput, match="wrench"):
        StepProblem(allegro, set_grasp, CONTACT, wrench=(1.0, 2.0))


def test_corners_that_fail_are_rechosen_from_equilibrium_at_the_steps_joints(allegro, set_grasp, monkeypatch):
    """With corner choices the rows cannot hold, the step fails without the re-choice and holds with it."""
    prob = StepProblem(allegro, set_grasp, CONTACT, restart=False)
    targets, com = _step(set_grasp, np.random.default_rng(5), 0.0005)
    assert prob.solve(targets, com, set_grasp.q).success
    rechoose = type(prob.forces).rechoose
    monkeypatch.setattr(type(prob.forces), "rechoose", lambda *a: None)
    choices = list(itertools.product(range(4), repeat=3))
    np.random.default_rng(6).shuffle(choices)
    bad = next(c for c in choices if not prob.solve(targets, com, set_grasp.q, corners=c).success)
    monkeypatch.setattr(type(prob.forces), "rechoose", rechoose)
    res = prob.solve(targets, com, set_grasp.q, corners=bad)
    assert res.success, res.message
    eq = _eq(allegro, set_grasp, res.q, com)
    assert eq.holds and res.aux[-1] <= float(eq.margin) + TOL


def test_a_six_vector_wrench_is_the_weight_when_it_equals_it(trifinger):
    """The weight given as a (6,) wrench about the world origin at the step's centre: the same step as "gravity"."""
    from graspopt.contact.wrench import gravity_wrench, object_mass

    hand, grasp = trifinger
    targets, com = _step(grasp, np.random.default_rng(2), 0.001)
    w = tuple(gravity_wrench(object_mass(grasp.obj), com))
    a = StepProblem(hand, grasp, CONTACT, redundancy="min-beta-change", wrench="gravity", restart=False)
    b = StepProblem(hand, grasp, CONTACT, redundancy="min-beta-change", wrench=w, restart=False)
    ra, rb = a.solve(targets, com, grasp.q), b.solve(targets, com, grasp.q)
    assert not ra.violated and not rb.violated
    np.testing.assert_allclose(rb.q, ra.q, atol=1e-9)
    assert rb.aux[-1] == pytest.approx(ra.aux[-1], abs=1e-9)
    # a torque the fingers cannot give without more margin changes the answer: the rows read it
    c = StepProblem(
        hand, grasp, CONTACT, redundancy="min-beta-change", wrench=(*w[:3], *(np.array(w[3:]) + 0.02)), restart=False
    )
    rc = c.solve(targets, com, grasp.q)
    assert rc.violated or abs(rc.aux[-1] - ra.aux[-1]) > 1e-4
