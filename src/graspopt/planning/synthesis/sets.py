"""Three- and four-finger grasp synthesis: seeded starts, the multi-start search, the choice of a set.

``synthesize_grasp(hand, sphere, material, fingers=[three or four names])`` lands here
(:func:`synthesize_set`); so does any finger set against a load (``wrench="gravity"``). The NLP
is :class:`~graspopt.planning.synthesis.problem.SynthesisNLP` with the force form of
:mod:`~graspopt.solvers.nlp.forces` as its equilibrium rows; every grasp it returns is
confirmed by :func:`graspopt.equilibrium` with the same fingers and wrench (the n-finger corner
model's branch and bound, an independent path) with margin >= ``min_margin``, and by Pinocchio
FK (every contact on the surface to :data:`~graspopt.planning.synthesis.synthesize.ACCEPT_TOLERANCE`).

**Starts** (:func:`set_starts`): each finger's joints are sampled in their limits as for pairs;
a sample whose pad faces a sphere of radius R touching it at c implies the centre ``c + R n``.
For the first finger's samples (the anchors), every other finger takes the sample whose implied
centre lies nearest (plus a penalty for a contact within R of one already chosen); the
anchors with the smallest summed squared distance (over R²) start, the centre at the mean of
the implied centres (starts whose centres lie within R/2 of a better one's are skipped:
:data:`DIVERSE`), each fingertip at a seeded corner of its box.

**Which start's grasp**: the accepted solutions (every NLP row within
:data:`~graspopt.planning.synthesis.synthesize.ACCEPT_TOLERANCE`) are ranked by the NLP's own
measure, whose margin term bounds :func:`graspopt.equilibrium`'s from below; the first that
equilibrium() and FK confirm is the set's grasp, its measure recomputed with equilibrium()'s
margin. (Confirming every start costs one n-finger branch and bound each, 0.1-0.7 s.)

**Choosing between pairs and sets** (``fingers=None`` on a hand of three fingers or more,
:func:`prefer_set`): the pairs are searched exactly as before; then the :data:`MAX_SETS`
best-started sets of three and four fingers (:data:`CHOOSE_STARTS` starts, at the room the pair
kept). A set replaces the best pair only when its measure
beats the pair's by :data:`SET_ADVANTAGE` with no less equilibrium margin (or when no pair
holds the object), and
``grasp.synthesis.why`` says which won and by how much; otherwise the pair's grasp is returned
unchanged (its ``why`` says the best set's measure). Two-finger hands (the prototype) never get
here: their synthesis, and the paper's start, do not change.

Spheres only: a cube's three- and four-finger grasps need a face per finger (not built here);
they are refused by name.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass, replace

import numpy as np

from ...contact.materials import DEFAULT_GRIP_FORCE, SoftContact
from ...contact.wrench import gravity_wrench, object_mass
from ...errors import GraspNotFound, InvalidInput
from ...model.grasp import Grasp, assemble_grasp
from ...model.hand import Hand
from ...model.objects import Sphere
from ...solvers.nlp.forces import ForceEquilibrium, least_apart
from .problem import SynthesisNLP
from .starts import _samples
from .synthesize import (
    _CACHE,
    _CACHE_LOCK,
    ACCEPT_TOLERANCE,
    MAX_FINGERS,
    PairOutcome,
    SynthesisReport,
    _fixed_points,
    _ranked,
    _score,
)

__all__ = [
    "CHOOSE_STARTS",
    "DIVERSE",
    "MAX_SETS",
    "SET_ADVANTAGE",
    "SET_FACING_TOLERANCE",
    "SetStarts",
    "prefer_set",
    "set_starts",
    "synthesize_set",
]

#: With ``fingers=None``, how many sets of three or four fingers (best start first) are solved.
#: Chosen: 1, the best-started set: the choice then costs one set's search beside the pairs' (each set
#: costs 1-3 s on the Allegro, and a set rarely beats a pair by :data:`SET_ADVANTAGE`).
MAX_SETS = 1
#: With ``fingers=None``, the starts of the set's search (at most ``starts``). Chosen: 3, half
#: the default: the set is a challenger to a grasp already found (on the Allegro, 5-6 of 6 tripod
#: starts reach a grasp), and the choice should not cost more than the pairs' search.
CHOOSE_STARTS = 3
#: Largest angle between a pad normal and the inward surface normal for three or four fingers
#: [rad] (the default when ``facing_tolerance`` is not given). Chosen: 25°. Fingers that stand
#: side by side cannot all face a small sphere's centre: on the Allegro and the 60 mm sphere,
#: 0 of 6 four-finger starts reached a grasp at the pairs' 10°, 5 of 6 at 25° (measured before
#: the surface-normal cone rows, which only make 10° stricter). A tilted pad cannot widen the
#: cone: each force also lies in the cone about the surface normal
#: (:mod:`~graspopt.solvers.nlp.forces`). It stays below the stiffest material's λ
#: (Dragon Skin 30, 28°).
SET_FACING_TOLERANCE = math.radians(25.0)
#: How much a set's measure must beat the best pair's to replace it [-]. Chosen: 0.25, a quarter
#: of one term's range: e.g. a quarter of λ more margin (8° at λ = 34°) at the same distance to
#: the limits and conditioning. A set that only matches a pair does not displace it (a pair is
#: simpler to plan with, and the two-finger behaviour stays the default).
SET_ADVANTAGE = 0.25
# And the set must not hold with less margin than the pair: on the TriFinger Pro (60 mm) the
# tripod beat the pair by 0.34 with 0.01° of margin against 0.1°, and none of its ten motions
# could start (the CasADi step's equilibrium row is the pairs' some-line test, which no pair of
# that tripod meets); the pair plans 2 of 10.


@dataclass(frozen=True)
class SetStarts:
    """The starts of one finger set (see the module docstring).

    Attributes:
        z0: Per start the fingers' joints then the sphere's centre ``(nx + 3,)`` [rad, m].
        corners: Per start the corner index of each fingertip.
        scores: Per start its score (summed squared centre distances over R²), best first.
        max_distance: The largest distance between two sampled contacts of the set's first two
            fingers [m] (the error's "too big" bound).
    """

    z0: tuple[np.ndarray, ...]
    corners: tuple[tuple[int, ...], ...]
    scores: tuple[float, ...]
    max_distance: float


#: The starts' sphere centres keep at least this many radii apart [-]. Chosen: 1/2. The best
#: scores cluster around one pose; spread starts find room where the clustered ones do not
#: (Allegro, four fingers, 60 mm, seed 0: 0 of 6 clustered starts kept 5 mm of room, 12 did not
#: either; spread, the grasp keeps it; seeds 1 and 2 keep it either way, same margins).
DIVERSE = 0.5


def set_starts(
    hand: Hand,
    fingers: tuple[str, ...],
    diameter: float,
    q_rest: np.ndarray,
    limit_margin: float,
    samples: int,
    n_starts: int,
    rng: np.random.Generator,
) -> SetStarts:
    """The ``n_starts`` best sampled poses of ``fingers`` around a sphere of ``diameter`` [m]."""
    radius = 0.5 * diameter
    drawn = [_samples(hand, f, q_rest, limit_margin, samples, rng) for f in fingers]
    centres = [c + radius * n for _, c, n in drawn]  # the implied centre of each sample
    anchor = centres[0]
    score = np.zeros(samples)
    pick = [np.arange(samples)]
    chosen_c = [drawn[0][1]]
    for j in range(1, len(fingers)):
        d2 = np.sum((anchor[:, None] - centres[j][None]) ** 2, axis=-1) / radius**2  # (anchor, sample)
        for c_k in chosen_c:
            gap = np.linalg.norm(c_k[:, None] - drawn[j][1][None], axis=-1) / radius
            d2 = d2 + np.maximum(0.0, 1.0 - gap) ** 2
        best = np.argmin(d2, axis=1)
        score += d2[np.arange(samples), best]
        pick.append(best)
        chosen_c.append(drawn[j][1][best])
    z0, corners, order, chosen_m = [], [], [], []
    for a in np.argsort(score, kind="stable"):  # best first, centres DIVERSE apart (distinct starts)
        m0 = np.mean([centres[j][pick[j][a]] for j in range(len(fingers))], axis=0)
        if any(np.linalg.norm(m0 - m) < DIVERSE * radius for m in chosen_m):
            continue
        chosen_m.append(m0)
        order.append(a)
        xs = [drawn[j][0][pick[j][a]] for j in range(len(fingers))]
        z0.append(np.concatenate([*xs, m0]))
        if len(z0) == n_starts:
            break
    corners = [tuple(int(k) for k in rng.integers(0, 4, len(fingers))) for _ in z0]
    spread = np.linalg.norm(drawn[0][1][:, None] - drawn[1][1][None], axis=-1)
    return SetStarts(tuple(z0), tuple(corners), tuple(float(score[a]) for a in order), float(spread.max()))


def _problem(hand: Hand, fingers: tuple[str, ...], contact: SoftContact, n_fixed: int, room: bool, loaded: bool):  # noqa: ANN202
    form = ForceEquilibrium(len(fingers), loaded)
    key = (fingers, "sphere", float(contact.clearance_radius), n_fixed, room, form.key)
    with _CACHE_LOCK:
        per_hand = _CACHE.setdefault(hand, {})
        if key not in per_hand:
            per_hand[key] = SynthesisNLP(hand, fingers, "sphere", contact, n_fixed, room, equilibrium=form)
        return per_hand[key]


def _load(obj: Sphere, wrench: object, com: np.ndarray) -> np.ndarray | None:
    """The external force on the object [N] for ``wrench`` (None, or "gravity" at the density default)."""
    if wrench is None:
        return None
    return gravity_wrench(object_mass(obj), com)[:3]


def _check_wrench(wrench: object) -> None:
    if not (wrench is None or (isinstance(wrench, str) and wrench == "gravity")):
        raise InvalidInput(f"wrench: synthesis takes None (no load) or 'gravity', got {wrench!r}")


def _search(hand, obj, contact, candidates, opts, room_d):  # noqa: ANN001, ANN202
    """Solve the finger sets ``candidates`` ([(set, SetStarts)], best start first) at room ``room_d``."""
    outcomes: list[PairOutcome] = []
    best = None
    best_residual = math.inf
    radius = 0.5 * obj.diameter
    edge = max(contact.clearance_radius, 0.1 * radius)
    q_rest, wrench = opts["q_rest"], opts["wrench"]
    grip = contact.grip_force if contact.grip_force is not None else DEFAULT_GRIP_FORCE
    for fingers, ss in candidates:
        fixed = _fixed_points(hand, fingers, q_rest)
        nlp = _problem(hand, fingers, contact, len(fixed), room_d > 0, wrench is not None)
        nx = len(nlp.q_indices)
        found, residual = None, math.inf
        accepted = []
        for z0, corners in zip(ss.z0, ss.corners, strict=True):
            geometry = (radius, edge, opts["facing_tolerance"], opts["clearance"], np.zeros(3), fixed)
            p = nlp.parameters(q_rest, contact, opts["min_margin"], *geometry, opts["weights"].as_tuple(), room_d)
            load = _load(obj, wrench, z0[nx : nx + 3])  # the weight does not depend on where the centre is
            apart = least_apart([hand.finger(f).tip_radius for f in fingers])
            p = np.concatenate([p, nlp.form.values(contact, corners, opts["min_margin"], grip, load, apart)])
            z, _ = nlp.solve(z0, p, opts["limit_margin"])
            viol, _terms = nlp.violations(z, p, opts["limit_margin"])
            worst = float(viol.max(initial=0.0))
            residual = min(residual, worst)
            if worst > ACCEPT_TOLERANCE:
                continue
            accepted.append((float(_terms[-1]), z))
        # best NLP measure first (its margin is a lower bound of equilibrium()'s): the first that
        # equilibrium() and FK confirm is the set's grasp, with equilibrium()'s margin in its measure
        for _, z in sorted(accepted, key=lambda a: -a[0]):
            q = q_rest.copy()
            q[nlp.q_indices] = z[:nx]
            placed = obj.moved_to(z[nx : nx + 3])
            scored = _score(hand, placed, q, fingers, contact, opts["weights"], opts["min_margin"], nlp, wrench)
            if scored is not None:
                found = (scored[0], q, placed, scored[1], nlp.room_configurations(z, q))
                break
        best_residual = min(best_residual, residual)
        if found is None:
            outcomes.append(PairOutcome(fingers, False, None, None, residual, len(ss.z0), "no start reached a grasp"))
            continue
        outcomes.append(PairOutcome(fingers, True, found[0], found[3][0], 0.0, len(ss.z0), ""))
        if best is None or found[0] > best[0]:
            best = (found[0], found[1], found[2], fingers, found[3], found[4])
    return outcomes, best, best_residual


def _candidates(hand, obj, sets, opts):  # noqa: ANN001, ANN202
    out = []
    for k, fingers in enumerate(sets):
        rng = np.random.default_rng([int(opts["seed"]), 1000 + k])  # apart from the pairs' streams
        ss = set_starts(
            hand, fingers, obj.diameter, opts["q_rest"], opts["limit_margin"], opts["samples"], opts["starts"], rng
        )
        out.append((fingers, ss))
    out.sort(key=lambda c: c[1].scores[0])
    return out


def _best_of(hand, obj, contact, candidates, opts, fallback=True):  # noqa: ANN001, ANN202
    """(outcomes, best, residual, room kept), with the room fallback of the pairs' search if ``fallback``."""
    room = float(opts["room"])
    for room_d in [room, 0.0] if room > 0 and fallback else [room]:
        outcomes, best, residual = _search(hand, obj, contact, candidates, opts, room_d)
        if best is not None:
            return outcomes, best, residual, room_d
    return outcomes, None, residual, 0.0


def _report(best, outcomes, opts, room_kept, why_tail, t0) -> Grasp:  # noqa: ANN001
    measure, q, placed, fingers, terms, room_q = best
    ranked = _ranked(outcomes, fingers)
    wrench = opts["wrench"]
    why = (
        f"{'+'.join(fingers)}: measure {measure:.4f} (margin {math.degrees(terms[0]):.2f} deg"
        f"{' against gravity' if wrench == 'gravity' else ''}, limits {terms[1]:.3f}, "
        f"conditioning {terms[2]:.3f}, reach {terms[3]:.3f}; equilibrium() of the {len(fingers)} fingers confirms it)"
    )
    others = [o for o in ranked if o.found and o.fingers != fingers]
    if others:
        why += "; next " + ", ".join(f"{'+'.join(o.fingers)} {o.measure:.4f}" for o in others)
    room = float(opts["room"])
    if room > 0:
        why += (
            f"; keeps {1e3 * room:g} mm of motion room"
            if room_kept > 0
            else (f"; no grasp keeps {1e3 * room:g} mm of motion room: the grasp without room")
        )
    why += why_tail
    report = SynthesisReport(
        fingers=tuple(fingers),
        measure=measure,
        margin=terms[0],
        limits=terms[1],
        conditioning=terms[2],
        reach=terms[3],
        weights=opts["weights"],
        seed=int(opts["seed"]),
        seconds=time.perf_counter() - t0,
        room=float(room_kept) if room_q else 0.0,
        room_q=room_q,
        pairs=tuple(ranked),
        why=why,
    )
    return replace(assemble_grasp(opts["hand"], placed, q, fingers), synthesis=report)


def _not_found(names, candidates, obj, residual, wrench) -> GraspNotFound:  # noqa: ANN001
    labels = ["+".join(f) for f in names]
    spans = [ss.max_distance for _, ss in candidates]
    size = obj.diameter
    if spans and size > max(spans):
        hint = f"the sphere is too big for these fingers: make it smaller than {1e3 * max(spans):.0f} mm"
    else:
        hint = "try fewer or other fingers (a pair), another seed, more starts, or a smaller min_margin / clearance"
        if wrench is not None:
            hint += ", or no load (wrench=None)"
    best = min((ss.scores[0] for _, ss in candidates), default=math.inf)
    return GraspNotFound(
        labels,
        residual,
        f"no start of the {obj.label} reached a grasp (best start: sampled pads {math.sqrt(best) * 0.5e3 * size:.1f} "
        "mm from a common sphere centre)",
        hint,
    )


def _options(hand: Hand, obj: object, kind: str, opts: dict) -> None:
    if kind != "sphere":
        raise InvalidInput(
            f"obj: three- and four-finger synthesis (and synthesis against a load) takes a Sphere, got {obj.label}; "
            "give two fingers (and no wrench) for a cube"
        )
    _check_wrench(opts["wrench"])
    opts["hand"] = hand


def synthesize_set(hand: Hand, obj: Sphere, contact: SoftContact, fingers: tuple[str, ...], opts: dict) -> Grasp:
    """The grasp of ``fingers`` (two to four; two only with a load), module docstring.

    ``opts``: the checked keywords of :func:`~graspopt.planning.synthesis.synthesize_grasp`
    (``seed, starts, samples, min_margin, weights, facing_tolerance, limit_margin, clearance,
    q_rest, room, wrench, t0``).

    Raises:
        GraspNotFound: no start reached a grasp that equilibrium() confirms (best residual, hint).
        InvalidInput: a cube, or a wrench other than None / "gravity".
    """
    if len(fingers) > MAX_FINGERS:
        raise InvalidInput(
            f"fingers: name two to {MAX_FINGERS} fingers with a wrench (this hand has {len(fingers)}: "
            f"{', '.join(fingers)})"
        )
    _options(hand, obj, "sphere" if isinstance(obj, Sphere) else "cube", opts)
    candidates = _candidates(hand, obj, [tuple(fingers)], opts)
    outcomes, best, residual, room_kept = _best_of(hand, obj, contact, candidates, opts)
    if best is None:
        raise _not_found([tuple(fingers)], candidates, obj, residual, opts["wrench"])
    return _report(best, outcomes, opts, room_kept, "", opts["t0"])


def every_set(hand: Hand, sizes: tuple[int, ...]) -> list[tuple[str, ...]]:
    """Every finger set of the given sizes, in the hand's finger order."""
    names = [f.name for f in hand.fingers]
    return [s for k in sizes if k <= len(names) for s in itertools.combinations(names, k)]


def prefer_set(
    hand: Hand, obj: object, contact: SoftContact, pair: Grasp | None, error: GraspNotFound | None, opts: dict
) -> Grasp:
    """``fingers=None`` on a hand of three fingers or more: the best pair, or a set that clearly wins.

    ``pair`` is the pairs' search's grasp (None with ``error``, its GraspNotFound). The
    :data:`MAX_SETS` best-started sets of three and four fingers are solved from
    :data:`CHOOSE_STARTS` starts, at the motion room the pair kept (no fallback: a set that
    replaces the pair keeps as much room; with no pair, the room and its fallback as usual); a set
    wins when its measure is at least the pair's plus :data:`SET_ADVANTAGE` and its margin is at
    least the pair's, or when no pair holds.
    """
    if not isinstance(obj, Sphere):
        if error is not None:
            raise error
        return pair
    _options(hand, obj, "sphere", opts)
    # compared at the room the pair kept (no fallback), from CHOOSE_STARTS starts
    opts = dict(opts, starts=min(int(opts["starts"]), CHOOSE_STARTS))
    if pair is not None:
        opts["room"] = float(pair.synthesis.room)
    candidates = _candidates(hand, obj, every_set(hand, (3, 4)), opts)[:MAX_SETS]
    outcomes, best, _residual, room_kept = _best_of(hand, obj, contact, candidates, opts, fallback=pair is None)
    if pair is None:
        if best is None:
            raise error
        return _report(best, outcomes, opts, room_kept, "; no pair holds the object", opts["t0"])
    rep = pair.synthesis
    if best is not None and best[0] >= rep.measure + SET_ADVANTAGE and best[4][0] >= rep.margin:
        tail = (
            f"; beats the best pair {'+'.join(rep.fingers)} ({rep.measure:.4f}) by more than {SET_ADVANTAGE:g} "
            f"with no less margin ({math.degrees(rep.margin):.2f} deg)"
        )
        pairs = [replace(o, reason="" if o.found else o.reason) for o in rep.pairs]  # the report lists both
        return _report(best, outcomes + pairs, opts, room_kept, tail, opts["t0"])
    if best is None:
        note = f"; no set of three or four fingers reached a grasp ({', '.join('+'.join(f) for f, _ in candidates)})"
    elif best[0] < rep.measure + SET_ADVANTAGE:
        note = f"; the best set {'+'.join(best[3])} ({best[0]:.4f}) does not beat it by {SET_ADVANTAGE:g}"
    else:
        note = (
            f"; the best set {'+'.join(best[3])} ({best[0]:.4f}) beats it by {SET_ADVANTAGE:g} but holds with less "
            f"margin ({math.degrees(best[4][0]):.2f} deg)"
        )
    seconds = time.perf_counter() - opts["t0"]
    return replace(pair, synthesis=replace(rep, why=rep.why + note, seconds=seconds))
