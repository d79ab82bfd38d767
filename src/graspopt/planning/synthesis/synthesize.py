"""``synthesize_grasp``: multi-start search over finger pairs, the report of what was chosen and why."""

from __future__ import annotations

import itertools
import math
import threading
import time
import weakref
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ...contact.equilibrium import equilibrium
from ...contact.fingertips import contact_frames
from ...contact.materials import Material, SoftContact, resolve_contact
from ...errors import GraspNotFound, GraspoptError, HandModelError, InvalidInput
from ...model.grasp import Grasp, assemble_grasp, distinct_fingers
from ...model.hand import Hand
from ...model.objects import Cube, GraspedObject, Sphere
from ...model.placed import place_contacts
from .problem import LIMIT_SHARPNESS, ROOM_DIRECTIONS, SynthesisNLP
from .starts import OPPOSED, pair_starts

__all__ = [
    "CLEARANCE",
    "FACING_TOLERANCE",
    "LIMIT_MARGIN",
    "MOTION_MARGIN",
    "ROOM",
    "PairOutcome",
    "SynthesisReport",
    "SynthesisWeights",
    "synthesize_grasp",
]

#: Largest angle between a pad normal and the object's inward surface normal [rad]. Chosen:
#: 10°, a third of the softest material's friction angle (λ ≈ 28°-34°), so a facing error alone
#: never empties the cones; the measure pushes the pads further into alignment.
FACING_TOLERANCE = math.radians(10.0)

#: Fraction of each joint's range kept free at both ends [-]. Chosen: 5 %, about 5° on the
#: Allegro's and the prototype's 100°-140° ranges, so a grasp can move either way.
LIMIT_MARGIN = 0.05

#: Least distance of a finger's joints and link midpoints (and the palm's points) from the
#: object's surface [m]. Chosen: 2 mm, the order of a link's half-thickness
#: beyond its axis that the joint points do not model (links 8-10 mm in radius are partly
#: covered by the pads), small against the 50-70 mm objects.
CLEARANCE = 0.002

#: Default motion room [m]: every grasping finger's contact must reach c ± ROOM along each world
#: axis within the limit margin (:mod:`graspopt.planning.synthesis.problem`, "Motion room").
#: Chosen: 5 mm, the study's translations (studies/any_hand.py moves the object ±5 mm; the ±5°
#: turns move a 60 mm sphere's contacts 2.6 mm). Without it the Allegro's thumb contact sat on
#: its workspace's edge and 6/10 motions stopped there (/work/notes/room.md has the runs).
ROOM = 0.005

#: Least equilibrium margin of a grasp that keeps the motion room [rad]. Chosen: 5°, the study's
#: turns. Without it the room grasps sat on the smooth equilibrium constraint (0.1° of margin
#: on the Allegro and the TriFinger: 5/10 and 2/10 motions complete in studies/any_hand.py);
#: with 2° both complete 10/10, the Allegro's plans halving 35 times; with 5° 10/10 and 10/10
#: with no halving (/work/notes/complete.md).
MOTION_MARGIN = math.radians(5.0)

#: The object's half-width must be at least this many clearance radii r: the contact patch
#: (Hertz radius r) must be small against the object for the soft-contact model to hold, and
#: the contacts' clearance boxes (half-diagonal √2 r) must fit on it apart from each other.
MIN_SIZE_IN_CLEARANCE_RADII = 3.0

#: A synthesised grasp is accepted when every constraint row of the NLP is met to this
#: (scaled rows: ~m/m, rad-like) and every contact lies on the surface to this [m].
ACCEPT_TOLERANCE = 1e-8

#: The most fingers one synthesised grasp takes (three and four: :mod:`.sets`).
MAX_FINGERS = 4


@dataclass(frozen=True)
class SynthesisWeights:
    """The weights of the synthesis measure ``Q = margin·M + limits·L + conditioning·K + reach·R``.

    M (equilibrium margin / λ), L (distance to the joint limits), K (contact-Jacobian
    conditioning) and R (room to reach) each lie in [0, 1] (:mod:`graspopt.planning.synthesis.problem`). The
    defaults weigh the first three equally and leave R out (``reach=0``; with reach = 1 the
    Allegro's index-thumb pinch kept 1.3° of margin instead of 7.5° and still could not move
    away from the palm): a grasp needs margin to keep (what a motion consumes), room in
    every joint and a well-conditioned finger to move at all (with the mean of L and the
    product-form K at weights 0.5 and 0.25 the optimiser parked the Allegro's distal joints on
    their bounds next to a thumb singularity, and no 5 mm motion could start).
    """

    margin: float = 1.0
    limits: float = 1.0
    conditioning: float = 1.0
    reach: float = 0.0

    def __post_init__(self) -> None:
        for k in ("margin", "limits", "conditioning", "reach"):
            v = getattr(self, k)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise InvalidInput(f"weights.{k}: expected a finite value >= 0, got {v!r}")

    def as_tuple(self) -> tuple[float, float, float, float]:
        """(margin, limits, conditioning, reach)."""
        return (float(self.margin), float(self.limits), float(self.conditioning), float(self.reach))


@dataclass(frozen=True)
class PairOutcome:
    """What the search found for one finger pair.

    Attributes:
        fingers: The pair.
        found: Whether a grasp was found.
        measure: Its measure Q (None if none found).
        margin: Its equilibrium margin by :func:`graspopt.equilibrium` [rad] (None if none).
        residual: The smallest largest-constraint violation over its starts (0 when found).
        starts: Starts solved (0 when the pair was not solved).
        reason: One line: why it was (not) chosen.
    """

    fingers: tuple[str, str]
    found: bool
    measure: float | None
    margin: float | None
    residual: float
    starts: int
    reason: str


@dataclass(frozen=True)
class SynthesisReport:
    """How a synthesised grasp was found (``Grasp.synthesis``).

    Attributes:
        fingers: The chosen pair.
        measure: Its measure Q (:class:`SynthesisWeights`).
        margin: Its equilibrium margin by :func:`graspopt.equilibrium` [rad].
        limits: L, its mean distance to the joint limits in [0, 1].
        conditioning: K, its mean contact-Jacobian conditioning in [0, 1].
        reach: R, its mean room to reach in [0, 1].
        weights: The weights used.
        seed: The seed of the starts.
        seconds: Wall time of the synthesis [s].
        room: The motion room the grasp keeps [m] (0: none asked, or the fallback without it).
        room_q: Per grasping finger, its auxiliary configurations ``(6, nq)`` [rad] that put
            the contact at ``c ± room`` along ±x, ±y, ±z (rows as
            :data:`~graspopt.planning.synthesis.problem.ROOM_DIRECTIONS`); empty without room.
        pairs: Every pair considered, best first.
        why: One line: why this pair.
    """

    fingers: tuple[str, ...]
    measure: float
    margin: float
    limits: float
    conditioning: float
    reach: float
    weights: SynthesisWeights
    seed: int
    seconds: float
    room: float = 0.0
    room_q: dict = field(default_factory=dict)
    pairs: tuple[PairOutcome, ...] = field(default=())
    why: str = ""


_CACHE: weakref.WeakKeyDictionary[Hand, dict] = weakref.WeakKeyDictionary()
_CACHE_LOCK = threading.Lock()


def _problem(
    hand: Hand, fingers: tuple[str, str], kind: str, contact: SoftContact, n_fixed: int, room: bool
) -> SynthesisNLP:
    key = (fingers, kind, float(contact.clearance_radius), n_fixed, room)
    with _CACHE_LOCK:
        per_hand = _CACHE.setdefault(hand, {})
        if key not in per_hand:
            per_hand[key] = SynthesisNLP(hand, fingers, kind, contact, n_fixed, room)
        return per_hand[key]


def _fixed_points(hand: Hand, fingers: Sequence[str], q_rest: np.ndarray) -> np.ndarray:
    """The palm's points the object must clear: its origin and every other finger's base [m].

    The other fingers' links are not in the set: they are free to fold out of the way (at the
    straight rest pose the Allegro's middle finger stands where the index-thumb pinch holds the
    object, and keeping clear of it pushed the grasp to the thumb's workspace edge).
    """
    points = [np.zeros(3)]
    for f in hand.fingers:
        if f.name not in fingers:
            points.append(hand.frame_placement(hand.model.names[f.joint_ids[0]], q_rest).translation)
    return np.array(points)


def _check(hand: Hand, obj: object, fingers: Sequence[str] | None, seed: object, min_margin: float, contact):  # noqa: ANN001, ANN202
    if not isinstance(obj, (Sphere, Cube)):
        raise InvalidInput(f"obj: expected a graspopt.Sphere or graspopt.Cube, got {type(obj).__name__}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InvalidInput(f"seed: expected an integer >= 0, got {seed!r}")
    if len(hand.fingers) < 2:
        raise HandModelError(
            f"grasp synthesis needs a hand with two fingers or more; this one has {[f.name for f in hand.fingers]} "
            "(name the fingertips with load_hand(..., tips=...))"
        )
    lam = contact.friction_angle
    if not (math.isfinite(min_margin) and 0.0 <= min_margin < lam):
        raise InvalidInput(
            f"min_margin: expected a value in [0, {lam:.6f}) rad (the friction angle), got {min_margin!r}"
        )
    names = distinct_fingers(hand, fingers) if fingers is not None else None
    if names is not None and not 2 <= len(names) <= MAX_FINGERS:
        raise InvalidInput(
            f"fingers: grasp synthesis takes two fingers or more, at most {MAX_FINGERS}, "
            f"got {len(names)} ({', '.join(names) or 'none'})"
        )
    for f in names or [f.name for f in hand.fingers]:
        try:
            contact_frames(hand, hand.neutral(), (f,))
        except HandModelError as exc:
            raise HandModelError(f"grasp synthesis cannot use finger {f!r}: {exc}") from exc
    return names


def synthesize_grasp(
    hand: Hand,
    obj: GraspedObject,
    material: str | Material | SoftContact,
    *,
    fingers: Sequence[str] | None = None,
    seed: int = 0,
    starts: int = 6,
    samples: int = 400,
    max_pairs: int = 3,
    min_margin: float = 0.0,
    weights: SynthesisWeights | None = None,
    facing_tolerance: float | None = None,
    limit_margin: float = LIMIT_MARGIN,
    clearance: float = CLEARANCE,
    rest: object = None,
    room: float = ROOM,
    motion_margin: float = MOTION_MARGIN,
    wrench: str | None = None,
) -> Grasp:
    """A grasp of ``obj`` by two to four fingers, found by optimisation (:mod:`graspopt.planning.synthesis`).

    Args:
        hand: The hand.
        obj: A :class:`~graspopt.Sphere` or :class:`~graspopt.Cube` (its ``com`` and a cube's
            ``rotation`` are ignored: the synthesis places and turns it).
        material: Fingertip material (name or :class:`Material`) or a resolved contact.
        fingers: The grasping fingers: two (the 16-line test's NLP), three or four (a sphere:
            the force form of :mod:`~graspopt.solvers.nlp.forces`, confirmed by
            :func:`graspopt.equilibrium` with these fingers), or None: every pair, and on a
            hand of three fingers or more the best sets of three and four, which replace the
            best pair only when they clearly beat it (:mod:`~graspopt.planning.synthesis.sets`).
        seed: Seed of the sampled starts (the result is a function of it).
        starts: Starts solved per pair.
        samples: Poses sampled per finger for the starts.
        max_pairs: With ``fingers=None``, how many pairs (best sampled pinch first) are solved.
        min_margin: Least equilibrium margin of the grasp [rad].
        weights: The measure's weights (:class:`SynthesisWeights`).
        facing_tolerance: Largest angle between pad normal and inward surface normal [rad];
            not used on a cube by fingers with a tip sphere, whose contact is placed on it
            (:mod:`graspopt.model.placed`; ``grasp.hand`` then carries those contacts)
            (None: :data:`FACING_TOLERANCE` for pairs,
            :data:`~graspopt.planning.synthesis.sets.SET_FACING_TOLERANCE` for three or four fingers).
        limit_margin: Fraction of each joint's range kept free at both ends.
        clearance: Least distance of the other finger points from the surface [m].
        rest: The configuration of the joints that do not grasp [rad] (default: each joint at
            the value in its limits nearest 0, the URDF's zero pose where it can).
        room: Motion room [m]: each grasping finger's contact must also reach ``c ± room``
            along ±x, ±y, ±z inside the limit margin (auxiliary joint values witness it,
            ``grasp.synthesis.room_q``); 0 turns it off (a smaller NLP). Where no grasp keeps
            the room, the grasp without it is returned and ``grasp.synthesis.why`` says so.
        motion_margin: Least equilibrium margin asked together with the room [rad] (default
            :data:`MOTION_MARGIN`; at least ``min_margin``; unused with ``room=0``). The search
            solves every start without room, then with room from that grasp, both with this
            margin; the fallback is the best grasp without room, and, where no grasp keeps this
            margin at all, the best grasp of a second search with ``min_margin``.
        wrench: None (no load: the paper's squeeze) or ``"gravity"`` (the solid sphere's weight
            at its centre, :func:`graspopt.equilibrium`'s default density and grip force; a
            sphere, any finger set through the force form).

    Returns:
        The :class:`~graspopt.Grasp`, with ``grasp.synthesis`` the :class:`SynthesisReport`.

    Raises:
        GraspNotFound: no start reached a grasp (the message names the best residual and what
            to change: the object's size against what the pair or set spans, or other fingers);
            for three or four fingers, none that :func:`graspopt.equilibrium` confirms.
        HandModelError: a hand with fewer than two fingers, or a finger without a pad normal.
        InvalidInput: bad arguments (object type, fingers: fewer than two, more than four or one
            named twice, seed, margins); a cube with three or four fingers or a wrench; a wrench
            other than None and "gravity".
    """
    t0 = time.perf_counter()
    contact = resolve_contact(material)
    weights = SynthesisWeights() if weights is None else weights
    set_facing = facing_tolerance
    if facing_tolerance is None:
        from .sets import SET_FACING_TOLERANCE as set_facing

        facing_tolerance = FACING_TOLERANCE
    if not isinstance(weights, SynthesisWeights):
        raise InvalidInput(f"weights: expected a SynthesisWeights, got {type(weights).__name__}")
    for name, v, lo, hi in (
        ("facing_tolerance", facing_tolerance, 0.0, math.pi / 2),
        ("limit_margin", limit_margin, 0.0, 0.5),
        ("clearance", clearance, 0.0, math.inf),
    ):
        if not (isinstance(v, (int, float)) and lo <= v < hi):
            raise InvalidInput(f"{name}: expected a value in [{lo:g}, {hi:g}), got {v!r}")
    for name, v in (("starts", starts), ("samples", samples), ("max_pairs", max_pairs)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
            raise InvalidInput(f"{name}: expected an integer >= 1, got {v!r}")
    if not (isinstance(room, (int, float)) and not isinstance(room, bool) and 0.0 <= room < 0.1):
        raise InvalidInput(f"room: expected a distance in [0, 0.1) m, got {room!r} (e.g. 0.005 for 5 mm)")
    names = _check(hand, obj, fingers, seed, float(min_margin), contact)
    mm = motion_margin
    if isinstance(mm, bool) or not isinstance(mm, (int, float)) or not 0.0 <= mm < contact.friction_angle:
        raise InvalidInput(
            f"motion_margin: expected a value in [0, {contact.friction_angle:.6f}) rad (the friction angle), "
            f"got {motion_margin!r}"
        )
    q_rest = np.clip(0.0, hand.lower, hand.upper) if rest is None else hand.check_q(rest)
    opts = dict(seed=seed, starts=starts, samples=samples, min_margin=float(min_margin), weights=weights, t0=t0)
    opts.update(facing_tolerance=set_facing, limit_margin=limit_margin, clearance=clearance)
    opts.update(q_rest=q_rest, room=room, wrench=wrench)
    kind = "sphere" if isinstance(obj, Sphere) else "cube"
    size = obj.diameter if isinstance(obj, Sphere) else obj.size
    half = 0.5 * size
    edge = max(contact.clearance_radius, 0.1 * half)
    pairs = [names] if names is not None else list(itertools.combinations([f.name for f in hand.fingers], 2))
    if half < MIN_SIZE_IN_CLEARANCE_RADII * contact.clearance_radius:
        least = 2e3 * MIN_SIZE_IN_CLEARANCE_RADII * contact.clearance_radius
        raise GraspNotFound(
            ["+".join(p) for p in pairs],
            math.inf,
            f"the {obj.label} is too small for {contact.material.name}'s contact patch "
            f"(clearance radius {1e3 * contact.clearance_radius:.2f} mm)",
            f"make the object at least {least:.1f} mm wide, or use a harder material",
        )
    if wrench is not None or (names is not None and len(names) > 2):
        from . import sets  # three or four fingers, or a load: the force form

        return sets.synthesize_set(hand, obj, contact, names or tuple(f.name for f in hand.fingers), opts)
    with_sets = names is None and len(hand.fingers) > 2
    seeded = []
    for k, pair in enumerate(pairs):
        rng = np.random.default_rng([int(seed), k])
        seeded.append((pair, pair_starts(hand, pair, kind, size, q_rest, limit_margin, samples, starts, rng)))
    seeded.sort(key=lambda ps: ps[1].scores[0])
    fallback = ""
    setting = (hand, obj, kind, half, edge, size, contact, q_rest, facing_tolerance, clearance)
    room_margin = max(float(min_margin), float(motion_margin)) if room > 0 else float(min_margin)
    found = _search(seeded, setting, room_margin, limit_margin, weights, max_pairs, float(room))
    outcomes, best, best_residual = found[float(room)]
    if best is None and room > 0:
        outcomes, best, best_residual = found[0.0]
        if best is None and room_margin > min_margin:  # no grasp keeps the motion margin: search again without
            again = _search(seeded, setting, min_margin, limit_margin, weights, max_pairs, 0.0)
            outcomes, best, best_residual = again[0.0]
        fallback = (
            f"; no grasp keeps {1e3 * room:g} mm of motion room with {math.degrees(room_margin):g} deg of margin "
            f"(best residual {found[float(room)][2]:.2e}): the grasp without room"
        )
    if best is None:
        if with_sets:
            from . import sets

            return sets.prefer_set(hand, obj, contact, None, _not_found(pairs, seeded, obj, size, best_residual), opts)
        raise _not_found(pairs, seeded, obj, size, best_residual)
    measure, q, placed, pair, terms, room_q, on = best
    ranked = _ranked(outcomes, pair)
    others = [o for o in ranked if o.found and o.fingers != pair]
    why = (
        f"{'+'.join(pair)}: measure {measure:.4f} (margin {math.degrees(terms[0]):.2f} deg, "
        f"limits {terms[1]:.3f}, conditioning {terms[2]:.3f}, reach {terms[3]:.3f})"
    )
    if others:
        why += "; next " + ", ".join(f"{'+'.join(o.fingers)} {o.measure:.4f}" for o in others)
    elif len(pairs) > 1:
        why += "; the only pair that holds the object"
    kept = f"; keeps {1e3 * room:g} mm of motion room and {math.degrees(room_margin):g} deg of margin"
    why += fallback if fallback else (kept if room > 0 else "")
    report = SynthesisReport(
        fingers=pair,
        measure=measure,
        margin=terms[0],
        limits=terms[1],
        conditioning=terms[2],
        reach=terms[3],
        weights=weights,
        seed=int(seed),
        seconds=time.perf_counter() - t0,
        room=0.0 if fallback or not room_q else float(room),
        room_q=room_q,
        pairs=tuple(ranked),
        why=why,
    )
    grasp = replace(assemble_grasp(on, placed, q, pair), synthesis=report)
    if with_sets:
        from . import sets

        return sets.prefer_set(hand, obj, contact, grasp, None, opts)
    return grasp


def _ranked(outcomes: Sequence[PairOutcome], chosen: tuple[str, ...]) -> list[PairOutcome]:
    """The outcomes by measure, largest first: the chosen fingers' marked, the others' reason kept or their measure."""
    ranked = sorted(outcomes, key=lambda o: -(o.measure if o.measure is not None else -math.inf))
    return [
        replace(o, reason="chosen: the largest measure")
        if o.fingers == chosen
        else replace(o, reason=o.reason or f"measure {o.measure:.4f}")
        for o in ranked
    ]


def _search(seeded, setting, min_margin, limit_margin, weights, max_pairs, room):  # noqa: ANN001, ANN202
    """Solve the pairs in ``seeded`` (best sampled first), without and with motion room, in one pass.

    First every pair's starts without room (the smaller NLP, margin >= ``min_margin`` [rad]).
    Then, pairs taken by their best grasp's measure, the room NLP (``room`` [m]) from the
    :data:`ROOM_STARTS` best grasps of the pair, its auxiliary joints started by :func:`_aux_start`
    (a few Gauss-Newton steps to ``c ± room``) and IPOPT's multipliers warm-started from that
    grasp's (``SynthesisNLP.solve_warm``), so it starts next to feasible. A pair whose best
    grasp without room measures less than the best room grasp found is not solved with room: its
    room grasps, a subset of its grasps, cannot measure more at the optimum. Returns
    ``{room: (outcomes, best, best residual), 0.0: (...)}`` (one entry if ``room == 0``).
    """
    hand, obj, kind, half, edge, size, contact, q_rest, facing_tolerance, clearance = setting
    rooms = [0.0, room] if room > 0 else [0.0]
    outcomes: dict[float, list[PairOutcome]] = {r: [] for r in rooms}
    best: dict[float, tuple | None] = dict.fromkeys(rooms)
    best_residual = dict.fromkeys(rooms, math.inf)

    def attempt(pair, nlp, r, start, geometry, helper, warm=None):  # noqa: ANN001, ANN202
        """One solve, accepted (every row to ACCEPT_TOLERANCE) and scored by independent paths."""
        p = nlp.parameters(q_rest, contact, float(min_margin), *geometry, weights.as_tuple(), r)
        z, _, mult = nlp.solve_warm(start, p, limit_margin, warm)
        viol, _terms = nlp.violations(z, p, limit_margin)
        worst = float(viol.max(initial=0.0))
        if worst > ACCEPT_TOLERANCE:
            return worst, None
        q = q_rest.copy()
        q[nlp.q_indices] = z[: len(nlp.q_indices)]
        placed = obj.moved_to(z[len(nlp.q_indices) : len(nlp.q_indices) + 3])
        if kind == "cube":
            placed = replace(placed, rotation=nlp.cube_axes(z, helper))
        normals = nlp.tip_normals(z, helper)
        on = place_contacts(hand, q, normals) if normals else hand  # contacts on the tip spheres
        scored = _score(on, placed, q, pair, contact, weights, float(min_margin), nlp)
        if scored is None:
            return worst, None
        return worst, (scored[0], q, placed, scored[1], nlp.room_configurations(z, q), z, geometry, helper, on, mult)

    def record(r, pair, tried, residual, found, why=""):  # noqa: ANN001, ANN202
        best_residual[r] = min(best_residual[r], residual)
        if found is None:
            outcomes[r].append(PairOutcome(pair, False, None, None, residual, tried, why or "no start reached a grasp"))
            return
        outcomes[r].append(PairOutcome(pair, True, found[0], found[3][0], 0.0, tried, ""))
        if best[r] is None or found[0] > best[r][0]:
            best[r] = (found[0], found[1], found[2], pair, found[3], found[4], found[8])

    solved = []  # (pair, fixed points, its grasps without room, best first)
    for rank, (pair, ps) in enumerate(seeded):
        why_not = ""
        if ps.max_distance < size:
            why_not = f"not solved: contacts never {1e3 * size:g} mm apart (at most {1e3 * ps.max_distance:.0f})"
        elif rank >= max_pairs:
            why_not = f"not solved: its best sampled pinch ranks {rank + 1}"
        if why_not:
            for r in rooms:
                outcomes[r].append(PairOutcome(pair, False, None, None, math.inf, 0, why_not))
            continue
        fixed = _fixed_points(hand, pair, q_rest)
        nlp0 = _problem(hand, pair, kind, contact, len(fixed), False)
        nx = len(nlp0.q_indices)
        grasps, residual = [], math.inf
        for z0 in ps.z0:
            helper = _helper(z0[nx + 3 :]) if kind == "cube" else np.zeros(3)
            worst, got = attempt(pair, nlp0, 0.0, z0, (half, edge, facing_tolerance, clearance, helper, fixed), helper)
            residual = min(residual, worst)
            if got is not None:
                grasps.append(got)
        grasps.sort(key=lambda g: -g[0])
        record(0.0, pair, len(ps.z0), residual, grasps[0] if grasps else None)
        solved.append((pair, fixed, grasps, len(ps.z0)))
    if room > 0:
        for pair, fixed, grasps, tried in sorted(solved, key=lambda s: -(s[2][0][0] if s[2] else -math.inf)):
            if not grasps:
                record(room, pair, tried, math.inf, None)
                continue
            if best[room] is not None and grasps[0][0] <= best[room][0]:
                why = f"not solved with room: its best grasp without room measures {grasps[0][0]:.4f}"
                record(room, pair, 0, math.inf, None, why)
                continue
            nlp = _problem(hand, pair, kind, contact, len(fixed), True)
            found, residual = None, math.inf
            for _m, q, _placed, _terms, _rq, z, geometry, helper, _on, mult in grasps[:ROOM_STARTS]:
                start = _aux_start(hand, nlp, z, q, room, limit_margin)
                worst, got = attempt(pair, nlp, room, start, geometry, helper, mult)
                residual = min(residual, worst)
                if got is not None and (found is None or got[0] > found[0]):
                    found = got
            record(room, pair, min(len(grasps), ROOM_STARTS), residual, found)
    return {r: (outcomes[r], best[r], best_residual[r]) for r in rooms}


#: Grasps without room (the best of a pair's starts) from which the room NLP is solved, per pair.
#: Chosen: 2 — on the Allegro 4 of 11 room solves from every start succeeded, each failure costing
#: IPOPT's 100 iterations (~0.1 s); the room grasp chosen came from the best or second-best start.
ROOM_STARTS = 2

#: Gauss-Newton steps of :func:`_aux_start` per auxiliary configuration.
AUX_START_STEPS = 2


def _aux_start(hand: Hand, nlp: SynthesisNLP, z: np.ndarray, q: np.ndarray, room: float, limit_margin: float):  # noqa: ANN202
    """A start of the room NLP from a grasp ``z`` = (x, m[, e]) of the NLP without room, at joints ``q``.

    Each auxiliary configuration starts from the grasp's joints moved by :data:`AUX_START_STEPS`
    damped Gauss-Newton steps of the finger's contact towards ``c ± room`` (Pinocchio FK, central
    differences in the finger's independent joints), clipped inside the limit margin.
    """
    from ..stops import _jacobian

    lo, hi = hand.lower, hand.upper
    delta = limit_margin * (hi - lo)
    tips = hand.contact_points(q)
    blocks = []
    for f in nlp.fingers:
        idx = list(hand.finger(f).q_indices)
        for direction in ROOM_DIRECTIONS:
            target = tips[f] + room * direction
            qk = q.copy()
            for _ in range(AUX_START_STEPS):
                err = target - hand.contact_points(qk)[f]
                jac = _jacobian(hand, f, qk)
                step = jac.T @ np.linalg.solve(jac @ jac.T + 1e-6 * np.eye(3), err)
                qk[idx] = np.clip(qk[idx] + step, lo[idx] + delta[idx], hi[idx] - delta[idx])
            blocks.append(qk[idx])
    base = len(nlp.q_indices) + nlp.n_object
    return np.concatenate([z[:base], *blocks])


def _helper(e: np.ndarray) -> np.ndarray:
    """The world axis least aligned with ``e`` (the NLP completes the cube's axes with it)."""
    out = np.zeros(3)
    out[int(np.argmin(np.abs(e)))] = 1.0
    return out


def _score(hand, moved, q, pair, contact, weights, min_margin, nlp, wrench=None):  # noqa: ANN001, ANN202
    """The measure by independent numeric paths (FK, :func:`equilibrium` with ``pair``'s fingers), or None."""
    c = hand.contact_points(q)
    if max(abs(float(moved.surface_distance(c[f]))) for f in pair) > ACCEPT_TOLERANCE:
        return None
    load = {} if wrench is None else {"wrench": wrench, "obj": moved}
    try:
        eq = equilibrium(hand, q, contact, fingers=pair, **load)
    except GraspoptError:
        return None
    margin = float(eq.margin)
    if not (bool(eq.holds) and margin >= min_margin):
        return None
    idx = nlp.q_indices
    lo, hi = hand.lower[idx], hand.upper[idx]
    room = 1.0 - ((q[idx] - 0.5 * (lo + hi)) / (0.5 * (hi - lo))) ** 2
    limits = float(-np.log(np.mean(np.exp(-LIMIT_SHARPNESS * room))) / LIMIT_SHARPNESS)
    cond = []
    for f in pair:
        fo = hand.finger(f)
        cols = [int(hand.model.joints[j].idx_v) for j in fo.joint_ids]
        jac = hand.contact_jacobian(f, q)[:, cols]
        jjt = jac @ jac.T
        cond.append(float(max(np.linalg.det(jjt), 1e-30) ** (1.0 / 3.0) / (np.trace(jjt) / 3.0)))
    conditioning = float(np.mean(cond))
    w = weights.as_tuple()
    room = float(nlp.room(q))
    measure = w[0] * margin / contact.friction_angle + w[1] * limits + w[2] * conditioning + w[3] * room
    return measure, (margin, limits, conditioning, room)


def _not_found(pairs, seeded, obj, size, residual) -> GraspNotFound:  # noqa: ANN001
    names = ["+".join(p) for p in pairs]
    spans = [ps.opposed_distances for _, ps in seeded if ps.opposed_distances is not None]
    if not spans:
        return GraspNotFound(
            names,
            residual,
            f"no sampled pose of {' or '.join(names)} puts two pads facing each other within "
            f"{math.degrees(OPPOSED):.0f} deg",
            "these fingers cannot oppose: choose fingers that face each other (e.g. a thumb and another finger)",
        )
    lo, hi = min(s[0] for s in spans), max(s[1] for s in spans)
    if size > hi:
        hint = f"the object is too big: make it smaller than {1e3 * hi:.0f} mm"
    elif size < lo:
        hint = f"the object is too small: make it larger than {1e3 * lo:.0f} mm"
    else:
        hint = "try other fingers, another seed, more starts, or a smaller min_margin / clearance"
    return GraspNotFound(
        names,
        residual,
        f"the {obj.label} against facing-pad spans of {1e3 * lo:.0f}-{1e3 * hi:.0f} mm between the contacts",
        hint,
    )
