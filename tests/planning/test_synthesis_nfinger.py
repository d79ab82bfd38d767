"""Three- and four-finger grasp synthesis: the NLP's force rows against equilibrium(), and the grasps.

Independent paths: :func:`graspopt.contact.wrench.wrench_equilibrium` (the n-finger corner
model's branch and bound over HiGHS LPs) on frames built here, or from Pinocchio FK written here;
the sphere's surface written here. The NLP rows (:class:`ForceEquilibrium`) are solved here on
fixed frames with IPOPT over the forces only, so the two paths meet on the same grasps.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

import graspopt as go
from graspopt.contact.frames import ContactFrame
from graspopt.contact.materials import resolve_contact
from graspopt.contact.wrench import gravity_wrench, object_mass, wrench_equilibrium
from graspopt.model.generator import HandParameters
from graspopt.planning.synthesis.sets import SET_ADVANTAGE, SET_FACING_TOLERANCE
from graspopt.planning.synthesis.synthesize import LIMIT_MARGIN
from graspopt.solvers.nlp.forces import MIN_SHARE, ForceEquilibrium

MATERIAL = "ecoflex-00-30"
CONTACT = resolve_contact(MATERIAL)
RADIUS = 0.03  # [m] the 60 mm sphere
TOL = 1e-6  # [rad] IPOPT's solution of the rows here against the model's margin (both ~1e-9 exact)
TRIPOD = ("index", "middle", "thumb")


@pytest.fixture(scope="module")
def thumb_hand() -> go.Hand:
    """The generated hand whose thumb A opposes three fingers B, C, D."""
    return go.load_hand(HandParameters(name="thumb_three", n_fingers=4, thumb=True))


# --------------------------------------------------------------------------------------------
# The rows on fixed frames, forces only
# --------------------------------------------------------------------------------------------


def _frames_on_sphere(rng, n, tilt, spread=1.0):
    """n contacts on a sphere at the origin, pad normals within ``tilt`` of the inward normal."""
    out = []
    for _ in range(n):
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        u = (1.0 - spread) * np.array([0.0, 0.0, 1.0]) + spread * u
        u /= np.linalg.norm(u)
        c = RADIUS * u
        inward = -u
        axis = np.cross(inward, rng.normal(size=3))
        axis /= np.linalg.norm(axis)
        angle = tilt * rng.uniform()
        n_ = inward * math.cos(angle) + np.cross(axis, inward) * math.sin(angle)
        t1 = np.cross(n_, rng.normal(size=3))
        t1 /= np.linalg.norm(t1)
        out.append(ContactFrame(c, n_, t1))
    return out


def _rows_max_margin(frames, corners, load=None):
    """Solve the form's rows over (α, s) with the frames fixed: (rows met, largest s [rad])."""
    n = len(frames)
    form = ForceEquilibrium(n, load is not None)
    rows, lbg, ubg = [], [], []

    def add(_name, expr, lower, upper=math.inf):
        rows.append(expr)
        lbg.append(lower)
        ubg.append(upper)

    geo = [
        SimpleNamespace(c=ca.DM(f.point), n=ca.DM(f.normal), d=ca.DM(f.tangent1), t2=ca.DM(f.tangent2)) for f in frames
    ]
    margin, z, p = form.build(geo, ca.DM.zeros(3), RADIUS, add)
    solver = ca.nlpsol("rows", "ipopt", {"x": z, "p": p, "f": -margin, "g": ca.vertcat(*rows)}, {
        "ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False, "ipopt.tol": 1e-10,
        "ipopt.max_iter": 300,
    })  # fmt: skip
    grip = CONTACT.grip_force
    pv = form.values(CONTACT, corners, 0.0, grip, None if load is None else load, 0.0)
    floor = CONTACT.friction_angle - math.pi / 2 + 0.01  # θ < π/2: s* is the rows' own best margin
    pv[-2] = floor
    lo, hi = form.bounds()
    lo[-1] = floor
    out = solver(x0=form.start(), p=pv, lbx=lo, ubx=hi, lbg=lbg, ubg=ubg)
    g = np.array(ca.Function("g", [z, p], [ca.vertcat(*rows)])(out["x"], pv)).reshape(-1)
    met = bool(np.all(g >= np.array(lbg) - 1e-8) and np.all(g <= np.array(ubg) + 1e-8))
    return met, float(np.array(out["x"])[-1, 0])


def _model(frames, load=None):
    return wrench_equilibrium(
        frames, CONTACT.friction_coefficient, CONTACT.clearance_radius, load, grip_force=CONTACT.grip_force
    )


@pytest.mark.parametrize("n", [3, 4])
def test_rows_that_hold_imply_equilibrium_with_at_least_their_margin(n):
    """Soundness on seeded grasps: s* of the rows (any corner choice) <= equilibrium()'s margin."""
    rng = np.random.default_rng([11, n])
    checked = 0
    for _ in range(5 if n == 3 else 3):
        frames = _frames_on_sphere(rng, n, tilt=math.radians(10.0))
        eq = _model(frames)
        choices = [tuple(int(k) for k in eq.corners)] if eq.holds and (eq.corners >= 0).all() else []
        choices += [tuple(int(k) for k in rng.integers(0, 4, n)) for _ in range(2)]
        for corners in choices:
            met, s = _rows_max_margin(frames, corners)
            if met and s >= 0.0:
                checked += 1
                assert eq.holds and float(eq.margin) >= s - TOL, (corners, s, float(eq.margin))
    assert checked >= 4  # the check ran on grasps that hold


def test_rows_reach_equilibriums_margin_at_its_corners_where_every_pad_presses():
    """Tightness: pads facing the centre, equilibrium()'s own corners and forces within the rows' shares."""
    rng = np.random.default_rng(5)
    compared = 0
    for _ in range(12):
        frames = _frames_on_sphere(rng, 3, tilt=0.0)
        eq = _model(frames)
        if not eq.holds or (eq.corners < 0).any():
            continue
        pressed = np.einsum("ij,ij->i", eq.forces, np.stack([f.normal for f in frames]))
        if pressed.min() < 1.01 * MIN_SHARE / 3 * pressed.sum():
            continue
        met, s = _rows_max_margin(frames, tuple(int(k) for k in eq.corners))
        assert met and s == pytest.approx(float(eq.margin), abs=TOL)
        compared += 1
    assert compared >= 3


def test_rows_refuse_a_grasp_that_equilibrium_refuses_for_every_corner_choice():
    """Three pads on the sphere's top half, all pushing down: no squeeze; the rows find none either."""
    rng = np.random.default_rng(2)
    frames = _frames_on_sphere(rng, 3, tilt=math.radians(5.0), spread=0.3)
    eq = _model(frames)
    assert not eq.holds
    for corners in [(a, b, c) for a in range(4) for b in range(4) for c in range(4)][::5]:
        met, s = _rows_max_margin(frames, corners)
        assert not met or s < 0.0


def test_loaded_rows_imply_equilibrium_against_the_same_wrench():
    rng = np.random.default_rng(8)
    checked = 0
    load = gravity_wrench(0.05, np.zeros(3))
    for _ in range(4):
        frames = _frames_on_sphere(rng, 3, tilt=math.radians(10.0))
        eq = _model(frames, load)
        for corners in [tuple(int(k) for k in rng.integers(0, 4, 3)) for _ in range(2)]:
            met, s = _rows_max_margin(frames, corners, load=load[:3])
            if met and s >= 0.0:
                checked += 1
                assert eq.holds and float(eq.margin) >= s - TOL
    assert checked >= 2


# --------------------------------------------------------------------------------------------
# Synthesised grasps, checked by Pinocchio FK and the n-finger model on frames built here
# --------------------------------------------------------------------------------------------


def _check(hand, grasp, load=None):
    model, data = hand.model, hand.model.createData()
    pin.framesForwardKinematics(model, data, grasp.q)
    frames = []
    for f in grasp.fingers:
        c = data.oMf[hand.finger(f).contact_frame_id].translation.copy()
        assert abs(np.linalg.norm(c - grasp.obj.com) - grasp.obj.diameter / 2) <= 1e-8  # on the surface
        n = hand.pad_normal(f, grasp.q)
        inward = (grasp.obj.com - c) / np.linalg.norm(grasp.obj.com - c)
        assert math.acos(min(1.0, float(n @ inward))) <= SET_FACING_TOLERANCE + 1e-6
        frames.append(ContactFrame(c, n, hand.distal_direction(f, grasp.q)))
    idx = [i for f in grasp.fingers for i in hand.finger(f).q_indices]
    lo, hi = hand.lower[idx], hand.upper[idx]
    delta = LIMIT_MARGIN * (hi - lo)
    assert np.all(grasp.q[idx] >= lo + delta - 1e-9) and np.all(grasp.q[idx] <= hi - delta + 1e-9)
    eq = _model(frames, load)
    assert eq.holds and float(eq.margin) == pytest.approx(grasp.synthesis.margin, abs=1e-9)
    assert len(grasp.synthesis.fingers) == len(grasp.fingers) and "confirms it" in grasp.synthesis.why


def test_allegro_tripod_is_found_and_confirmed(allegro):
    g = go.synthesize_grasp(allegro, go.Sphere(diameter=0.060), MATERIAL, fingers=TRIPOD)
    assert g.fingers == TRIPOD and g.synthesis.room == 0.005
    _check(allegro, g)


def test_allegro_four_fingers_are_found_and_confirmed(allegro):
    four = ("index", "middle", "ring", "thumb")
    g = go.synthesize_grasp(allegro, go.Sphere(diameter=0.060), MATERIAL, fingers=four, room=0.0, starts=3)
    assert g.fingers == four
    _check(allegro, g)


def test_thumb_opposing_three_with_a_least_margin_is_deterministic(thumb_hand):
    kw = dict(fingers=("A", "B", "C", "D"), room=0.0, starts=3, min_margin=math.radians(20.0))
    g1 = go.synthesize_grasp(thumb_hand, go.Sphere(diameter=0.060), MATERIAL, **kw)
    g2 = go.synthesize_grasp(thumb_hand, go.Sphere(diameter=0.060), MATERIAL, **kw)
    assert np.array_equal(g1.q, g2.q) and np.array_equal(g1.com, g2.com)
    assert g1.synthesis.margin >= math.radians(20.0)
    _check(thumb_hand, g1)


def test_a_tripod_against_gravity_holds_the_weight(thumb_hand):
    g = go.synthesize_grasp(
        thumb_hand, go.Sphere(diameter=0.060), MATERIAL, fingers=("A", "B", "C"), wrench="gravity", room=0.0, starts=3
    )
    assert "against gravity" in g.synthesis.why
    mass = object_mass(g.obj)
    _check(thumb_hand, g, gravity_wrench(mass, g.obj.com))
    assert go.equilibrium(thumb_hand, g.q, MATERIAL, fingers=g.fingers, wrench="gravity", obj=g.obj).holds


def test_fingers_none_keeps_the_pair_unless_a_set_clearly_wins():
    hand = go.load_hand(HandParameters(name="thumb_two", n_fingers=3, thumb=True))
    g = go.synthesize_grasp(hand, go.Sphere(diameter=0.060), MATERIAL, starts=2, samples=100, room=0.0)
    why = g.synthesis.why
    if len(g.fingers) == 2:
        assert "the best set" in why and f"does not beat it by {SET_ADVANTAGE:g}" in why
    else:
        assert "beats the best pair" in why


# --------------------------------------------------------------------------------------------
# Bad input
# --------------------------------------------------------------------------------------------


def test_an_impossible_set_names_the_best_residual_and_what_to_change(allegro):
    with pytest.raises(
        go.GraspNotFound, match="index\\+middle\\+thumb.*too big for these fingers: make it smaller than"
    ) as info:
        go.synthesize_grasp(allegro, go.Sphere(diameter=0.4), MATERIAL, fingers=TRIPOD, room=0.0, starts=2)
    assert math.isfinite(info.value.residual) and info.value.residual > 1e-8
    with pytest.raises(go.GraspNotFound, match="too small"):
        go.synthesize_grasp(allegro, go.Sphere(diameter=0.005), MATERIAL, fingers=TRIPOD)


def test_bad_finger_sets_and_loads_raise_named_errors(allegro):
    s = go.Sphere(diameter=0.06)
    with pytest.raises(go.InvalidInput, match="'index' more than once"):
        go.synthesize_grasp(allegro, s, MATERIAL, fingers=("index", "thumb", "index"))
    with pytest.raises(go.InvalidInput, match="two fingers or more, at most 4, got 1"):
        go.synthesize_grasp(allegro, s, MATERIAL, fingers=("thumb",))
    with pytest.raises(go.InvalidInput, match="two fingers or more, at most 4, got 0"):
        go.synthesize_grasp(allegro, s, MATERIAL, fingers=())
    with pytest.raises(go.InvalidInput, match="takes a Sphere.*give two fingers"):
        go.synthesize_grasp(allegro, go.Cube(size=0.05), MATERIAL, fingers=TRIPOD)
    with pytest.raises(go.InvalidInput, match="wrench: synthesis takes None"):
        go.synthesize_grasp(allegro, s, MATERIAL, fingers=TRIPOD, wrench="up")
    five = go.load_hand(HandParameters(name="five", n_fingers=5))
    with pytest.raises(go.InvalidInput, match="two fingers or more, at most 4, got 5"):
        go.synthesize_grasp(five, s, MATERIAL, fingers=[f.name for f in five.fingers])
    with pytest.raises(go.InvalidInput, match="two to 4 fingers with a wrench"):
        go.synthesize_grasp(five, s, MATERIAL, wrench="gravity")


@pytest.mark.parametrize(
    ("gain", "margin_change", "set_wins"), [(0.3, 0.0, True), (0.3, -1e-3, False), (0.2, 0.1, False)]
)
def test_the_choice_rule_needs_the_advantage_and_no_less_margin(monkeypatch, proto, gain, margin_change, set_wins):
    """prefer_set on a found pair and a stand-in set result: the documented rule, and why says it."""
    from graspopt.planning.synthesis import sets

    pair = go.synthesize_grasp(proto, go.Sphere(diameter=0.060), MATERIAL, room=0.0, starts=1)
    rep = pair.synthesis
    terms = (rep.margin + margin_change, rep.limits, rep.conditioning, rep.reach)
    fake = (rep.measure + gain, pair.q, pair.obj, ("A", "B"), terms, {})
    monkeypatch.setattr(sets, "_candidates", lambda *a: [(("A", "B"), None)])
    monkeypatch.setattr(sets, "_best_of", lambda *a, **k: ([], fake, 0.0, 0.0))
    opts = dict(seed=0, starts=6, samples=10, min_margin=0.0, weights=rep.weights, t0=0.0, room=0.0, wrench=None)
    out = sets.prefer_set(proto, pair.obj, CONTACT, pair, None, opts)
    if set_wins:
        assert out.synthesis.measure == rep.measure + gain and "beats the best pair" in out.synthesis.why
    else:
        assert out.synthesis.measure == rep.measure and np.array_equal(out.q, pair.q)
        assert ("less margin" if gain > SET_ADVANTAGE else "does not beat it") in out.synthesis.why
