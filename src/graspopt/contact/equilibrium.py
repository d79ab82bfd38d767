"""Grasp equilibrium of a hand at a configuration: ``graspopt.equilibrium(hand, q, material)``.

The hand-level wrapper of :mod:`graspopt.contact.cones`: contact frames by forward kinematics
(:mod:`graspopt.contact.fingertips`), the clearance radius r and friction coefficient μ from the
material (:mod:`graspopt.contact.materials`), then the 16-line test of section II for every pair of
grasping fingers. Vectorised over a batch of configurations.

With more than two fingers, or with an external wrench (``wrench="gravity"`` or a 6-vector),
the verdict and margin come from the n-finger model of :mod:`graspopt.contact.wrench`; the
two-finger, no-load path is the 16-line test unchanged.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from .. import checks
from ..errors import InvalidInput
from ..model.grasp import check_hand
from ..model.hand import Hand
from ..model.objects import GraspedObject
from . import pair_fk
from .cones import (
    PairEquilibrium,
    PairwiseEquilibrium,
    pair_equilibrium,
    pairwise_equilibrium,
    prepared_pair,
)
from .fingertips import columns_after_fk, contact_frames
from .materials import DEFAULT_OBJECT_MASS, Material, SoftContact, resolve_contact
from .wrench import DEFAULT_GRAVITY_DIRECTION, WrenchEquilibrium, gravity_wrench, object_mass, wrench_equilibrium

__all__ = ["GraspEquilibrium", "PairAfterFK", "equilibrium"]

_FLOAT = np.dtype(float)


@dataclass(frozen=True, eq=False)
class GraspEquilibrium:
    """The equilibrium of a grasp at one configuration or a batch.

    For two fingers, ``pair`` is their :class:`~graspopt.contact.cones.PairEquilibrium`
    (A = ``fingers[0]``, B = ``fingers[1]``): its 16 lines, which lie in both cones, the margin.
    For more fingers, ``pairwise`` holds every pair and the grasp holds when some pair does
    (what that does and does not guarantee: :func:`graspopt.contact.cones.pairwise_equilibrium`);
    ``pair`` is then the best pair's result.

    Attributes:
        fingers: The grasping fingers.
        contact: The soft-contact parameters (r, μ) used.
        holds: Whether the grasp is in equilibrium: a Python ``bool`` for one configuration,
            a boolean array ``(N,)`` for a batch.
        margin: The best line's signed margin [rad], negative when the grasp fails: a Python
            ``float`` for one configuration, an array ``(N,)`` for a batch.
        pair: The pair result (best pair for more than two fingers; for a batch of a
            multi-finger hand, the first configuration's best pair).
        pairwise: Every pair's result, or None for two fingers.
        wrench: The n-finger result (:class:`~graspopt.contact.wrench.WrenchEquilibrium`,
            forces per finger [N]) when it decided ``holds`` and ``margin`` (more than two
            fingers, or a wrench), else None.
    """

    fingers: tuple[str, ...]
    contact: SoftContact
    holds: bool | np.ndarray
    margin: float | np.ndarray
    pair: PairEquilibrium
    pairwise: PairwiseEquilibrium | None
    wrench: WrenchEquilibrium | None = None

    @classmethod
    def _trusted(
        cls, fingers: tuple[str, ...], contact: SoftContact, holds: bool, margin: float, pair: PairEquilibrium
    ) -> GraspEquilibrium:
        """Two fingers' result from checked values (no ``__init__`` pass over the fields)."""
        obj = object.__new__(cls)
        fields = {"fingers": fingers, "contact": contact, "holds": holds, "margin": margin, "pair": pair}
        fields["pairwise"] = fields["wrench"] = None
        object.__setattr__(obj, "__dict__", fields)
        return obj

    def as_json(self) -> dict:
        """A JSON-ready summary (SI units)."""
        out = {
            "fingers": list(self.fingers),
            "material": self.contact.material.name,
            "clearance_radius": self.contact.clearance_radius,
            "friction_coefficient": self.contact.friction_coefficient,
            "holds": np.asarray(self.holds).tolist(),
            "margin": np.asarray(self.margin).tolist(),
        }
        if self.pair.batch_shape == ():
            out["holding_lines"] = np.flatnonzero(self.pair.holding).tolist()
        if self.wrench is not None:
            out["forces"] = np.asarray(self.wrench.forces).tolist()
        return out


def equilibrium(
    hand: Hand,
    q: object,
    material: str | Material | SoftContact,
    *,
    fingers: Sequence[str] | None = None,
    wrench: str | object | None = None,
    obj: GraspedObject | None = None,
    mass: float | None = None,
    gravity_direction: object = DEFAULT_GRAVITY_DIRECTION,
    grip_force: float | None = None,
) -> GraspEquilibrium:
    """Whether the grasp at ``q`` is in equilibrium (paper section II).

    Args:
        hand: The hand.
        q: Configuration ``(nq,)`` or batch ``(N, nq)`` [rad].
        material: Fingertip material (name or :class:`Material`) or a resolved contact.
        fingers: The grasping fingers (default: all fingers of the hand; at least two).
        wrench: None (no load, the paper), ``"gravity"`` (the object's weight at its centre of
            mass) or a ``(6,)`` / ``(N, 6)`` wrench on the object [N, N m], world frame.
        obj: The object, for ``"gravity"``: its centre of mass, and its mass from its size at
            :data:`~graspopt.contact.wrench.DEFAULT_DENSITY` unless ``mass`` is given. None: the
            centre of mass is the mean of the contact points, the mass ``mass`` or
            :data:`~graspopt.contact.materials.DEFAULT_OBJECT_MASS`.
        mass: The object's mass [kg] for ``"gravity"`` (> 0).
        gravity_direction: Direction of gravity in the world frame (default −z).
        grip_force: Largest normal force per fingertip [N] with a wrench (default: the
            contact's Hertz grip force, else :data:`~graspopt.contact.materials.DEFAULT_GRIP_FORCE`).

    With more than two fingers or a wrench, ``holds``/``margin`` come from
    :func:`graspopt.contact.wrench.wrench_equilibrium` (``result.wrench``).

    Raises:
        InvalidInput: fewer than two fingers, a finger named twice, a bad ``q`` (shape,
            NaN), μ <= 0 or r < 0, a wrench of the wrong shape or an unknown name, a mass
            <= 0, coincident contacts.
        FrameNotFound: an unknown finger name.
        UnknownMaterial: an unknown material name (the message lists the known ones).
    """
    if wrench is None and type(q) is np.ndarray and q.ndim == 1:  # one configuration: checks done once
        fast = _one_configuration(hand, q, material, fingers)
        if fast is not None:
            return fast
    contact, names = _arguments(hand, material, fingers)
    mu, r = contact.friction_coefficient, contact.clearance_radius
    if wrench is None and len(names) == 2:  # FK and the 16 lines compiled together: contact.pair_fk
        qq = hand.check_q(q, batch=True)
        p = _pair(hand, material, fingers) or pair_fk.build(hand, names, contact)  # type: ignore[arg-type]
        if qq.ndim == 1:
            h, x, pair = p.one(qq)  # type: ignore[misc] - qq is finite
            return GraspEquilibrium._trusted(names, contact, h, x, pair)
        pair = p.batch(qq)
        return GraspEquilibrium(names, contact, *_scalars(pair.holds, pair.margin), pair, None)
    frames = contact_frames(hand, q, names)
    w = _external_wrench(wrench, frames, names, obj, mass, gravity_direction)
    if w is not None or len(names) > 2:
        grip = grip_force if grip_force is not None else contact.grip_force
        res = wrench_equilibrium([frames[f] for f in names], mu, r, w, grip_force=grip)
    if len(names) == 2:
        pair = pair_equilibrium(frames[names[0]], frames[names[1]], mu, r)
        if w is not None:
            return GraspEquilibrium(names, contact, *_scalars(res.holds, res.margin), pair, None, res)
        return GraspEquilibrium(names, contact, *_scalars(pair.holds, pair.margin), pair, None)
    every = pairwise_equilibrium(frames, mu, r)
    best = np.asarray(every.best_pair)
    first = int(best.flat[0]) if best.ndim else int(best)
    pair = every.per_pair.select(first)
    if pair.batch_shape:
        pair = pair.select(0)
    return GraspEquilibrium(names, contact, *_scalars(res.holds, res.margin), pair, every, res)


def _arguments(
    hand: Hand, material: str | Material | SoftContact, fingers: Sequence[str] | None
) -> tuple[SoftContact, tuple[str, ...]]:
    """The checked contact and finger names of an ``equilibrium`` call."""
    check_hand(hand)
    contact = resolve_contact(material)
    given = [f.name for f in hand.fingers] if fingers is None else checks.names("fingers", fingers)
    names = tuple(hand.finger(f).name for f in given)
    if len(names) < 2:
        raise InvalidInput(f"fingers: expected at least two grasping fingers, got {list(names)}")
    if len(set(names)) != len(names):
        raise InvalidInput(f"fingers: expected two distinct fingers, got {list(names)}")
    return contact, names


class _OneGrasp(GraspEquilibrium):
    """One configuration's two-finger result, its ``pair`` made on first read.

    :func:`_single` makes one subclass per kept call whose class attributes are the fields
    that do not change from call to call (fingers, contact, ``pairwise`` and ``wrench`` None,
    and how to make the pair): an instance holds four entries (``holds``, ``margin``, the best
    line and the configuration's bytes). The pair is the full kernel's on those bytes: the
    same numbers. Printed, pickled and copied as a :class:`GraspEquilibrium`.
    """

    def __getattr__(self, name: str) -> PairEquilibrium:
        d = self.__dict__
        if name != "pair" or "_q" not in d:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        out = np.empty(96)
        self._full(self._packed, np.frombuffer(d["_q"]), out)
        # two threads may both make it: equal read-only pairs, either is kept
        pair = d["pair"] = pair_fk.one_pair(out, d["margin"], d["holds"], d["_best"], self._lam)
        return pair

    def __repr__(self) -> str:
        return "GraspEquilibrium" + GraspEquilibrium.__repr__(self)[len(type(self).__qualname__) :]

    def __reduce__(self) -> tuple:
        return GraspEquilibrium, (self.fingers, self.contact, self.holds, self.margin, self.pair, None, None)


def _pair(hand: Hand, material: str | Material | SoftContact, fingers: Sequence[str] | None) -> pair_fk.Prepared | None:
    """The call's checked two-finger part, built once per hand, fingers and material (None: not two fingers)."""
    found = _kept(hand, material, fingers)
    return None if found is None else found[1]


def _key(material: str | Material | SoftContact, fingers: Sequence[str] | None) -> tuple | None:
    """The cache key of a call's material and fingers (None: ``fingers`` neither None, a list nor a tuple)."""
    mk = material if type(material) is str else id(material)
    if fingers is None or type(fingers) is tuple:
        return mk, fingers
    if type(fingers) is list:
        return mk, tuple(fingers)
    return None


def _kept(hand: Hand, material: str | Material | SoftContact, fingers: Sequence[str] | None) -> tuple | None:
    """``(material, Prepared, one)`` kept for the call (built and kept now if new), None where not two fingers.

    ``one`` is :func:`_single` of the Prepared. Keyed by the material's name, or by the
    identity of a (frozen) Material or SoftContact, which the entry keeps alive; None also
    when ``fingers`` is neither None, a list nor a tuple (the call is then checked in full
    each time).
    """
    key = _key(material, fingers)
    if key is None:
        return None
    try:
        found = pair_fk.kept(hand, key)
        if found is None:
            contact, checked = _arguments(hand, material, fingers)
            if len(checked) == 2:
                p = pair_fk.build(hand, checked, contact)  # type: ignore[arg-type]
                # the caller's own SoftContact object, as resolve_contact gives it back
                found = (material, p, _single(p, material if type(material) is SoftContact else contact))
            else:
                found = (material, None, None)
            found = pair_fk.keep(hand, key, found)
    except TypeError:  # a finger name that is not hashable: the full checks name it
        return None
    # a key by id(material) found for another object (an id reused): not kept, checked in full; a key by
    # name is the name itself (an equal string built at run time finds it too)
    if (found[0] is not material and type(material) is not str) or found[1] is None:
        return None
    return found


def _single(p: pair_fk.Prepared, contact: SoftContact) -> Callable[[np.ndarray], GraspEquilibrium | None]:
    """``equilibrium(hand, q, contact, fingers=p.names)`` for a float array ``q`` ``(nq,)``, the constants bound.

    None for another dtype or length or a non-finite ``q`` (the full checks then name it).
    The lean kernel gives margin, verdict and best line; the result keeps ``q``'s bytes (the
    caller may change ``q``) for its pair, made on first read.
    """
    lean, packed, nq = p.lean_kernel, p.packed, p.nq
    fixed = {"fingers": p.names, "contact": contact, "pairwise": None, "wrench": None, "_lam": p.lam}
    fixed.update(_packed=packed, _full=staticmethod(p.packed_kernel))
    grasp = type(_OneGrasp.__name__, (_OneGrasp,), {"__qualname__": _OneGrasp.__qualname__, **fixed})
    new, floats = object.__new__, _FLOAT

    def one(q: np.ndarray) -> GraspEquilibrium | None:
        if q.dtype is not floats or q.shape[0] != nq:
            return None
        bad, x, h, bi = lean(packed, q)  # λ, r and the bounds are the tape's last row
        if bad != -1:
            if bad == -2:
                return None
            out = np.empty(96)
            p.packed_kernel(packed, q, out)  # the frames, for the message
            raise p._short(out, bad)
        g = new(grasp)
        d = g.__dict__
        d["holds"], d["margin"], d["_best"], d["_q"] = h, x, bi, q.tobytes()
        return g

    return one


def _one_configuration(
    hand: Hand, q: np.ndarray, material: str | Material | SoftContact, fingers: Sequence[str] | None
) -> GraspEquilibrium | None:
    """``equilibrium(hand, q, material, fingers=fingers)`` for an array ``q`` of one configuration.

    None where the lean path does not apply (not two fingers, ``fingers`` not a list or tuple,
    another length or dtype, a non-finite ``q``): the full checks then run and name what is wrong.
    A hand is found in the cache only if it was checked (its entry is made by :func:`_kept`).
    """
    key = _key(material, fingers)
    if key is None:
        return None
    try:
        found = pair_fk.kept(hand, key)
    except TypeError:  # a finger name that is not hashable
        return None
    if found is None:
        found = _kept(hand, material, fingers)
        if found is None:
            return None
    elif (found[0] is not material and type(material) is not str) or found[2] is None:
        return None
    return found[2](q)


class PairAfterFK:
    """``equilibrium(hand, q, contact, fingers=(a, b))`` for many ``q``, its checks done once.

    Two fingers, no wrench: each call evaluates the 16 lines at the configuration of the
    calling thread's last forward-kinematics pass on ``hand`` (:func:`~graspopt.contact.fingertips.frames_after_fk`),
    the same numbers as :func:`equilibrium` at that configuration (``tests/test_fast_paths.py``).
    The planner runs one pass per step for its contacts, β and this.
    """

    def __init__(self, hand: Hand, material: str | Material | SoftContact, fingers: Sequence[str]) -> None:
        check_hand(hand)
        self.contact = resolve_contact(material)
        self.hand = hand
        self.names = tuple(hand.finger(f).name for f in checks.names("fingers", fingers))
        if len(self.names) != 2 or self.names[0] == self.names[1]:
            raise InvalidInput(f"fingers: expected two distinct fingers, got {list(self.names)}")
        self.pair = prepared_pair(self.contact.friction_coefficient, self.contact.clearance_radius)

    def __call__(self, columns: Sequence[np.ndarray] | None = None) -> GraspEquilibrium:
        """The equilibrium at this thread's last FK configuration of the hand.

        ``columns``: the two fingers' frames of that pass, when the caller has read them
        already (:func:`~graspopt.contact.fingertips.columns_after_fk`).
        """
        pair = self.pair(*(columns_after_fk(self.hand, self.names) if columns is None else columns))
        return GraspEquilibrium(self.names, self.contact, bool(pair.holds), float(pair.margin), pair, None)


def _scalars(holds: np.ndarray, margin: np.ndarray) -> tuple[bool | np.ndarray, float | np.ndarray]:
    """Python ``bool`` / ``float`` for one configuration (0-d arrays), the arrays for a batch."""
    if np.ndim(holds) == 0:
        return bool(holds), float(margin)
    return holds, margin


def _external_wrench(
    wrench: object,
    frames: dict,
    names: tuple[str, ...],
    obj: GraspedObject | None,
    mass: float | None,
    direction: object,
) -> np.ndarray | None:
    """The wrench on the object [N, N m] (world frame) from ``equilibrium``'s arguments."""
    if wrench is None:
        return None
    if isinstance(wrench, str):
        if wrench != "gravity":
            raise InvalidInput(f"wrench: expected None, 'gravity' or a (6,) array, got {wrench!r}")
        if obj is not None:
            com = obj.com
            m = object_mass(obj) if mass is None else mass
        else:
            com = np.mean([frames[f].point for f in names], axis=0)
            m = DEFAULT_OBJECT_MASS if mass is None else mass
        return gravity_wrench(m, com, direction)
    return np.asarray(wrench, dtype=float)
