"""Two fingers' equilibrium straight from configurations: one compiled pass of FK and the 16 lines.

``graspopt.equilibrium(hand, q, material)`` for two fingers and no wrench comes here. What
does not change from call to call is checked and built once per hand, finger pair and material
(:func:`prepared`): the names, μ, r, λ = atan μ and the two fingers' kinematics tape
(:func:`graspopt.contact.fingertips.hand_tape`). A call then costs the configuration's check
(shape and dtype in Python, finiteness in the kernel), one compiled call and the result.

One configuration: the lean kernel (:func:`graspopt.contact.lines.one_fk_lean_kernel`: margin,
verdict and best line, on the packed tape) gives the verdict; the result's
:class:`~graspopt.contact.cones.PairEquilibrium` is made on first read by the full kernel
(:func:`~graspopt.contact.lines.one_fk_packed_kernel`, the same numbers), its fields read-only
views of that kernel's one output array. A batch (:func:`~graspopt.contact.lines.evaluate_fk`)
runs in chunks on the worker threads (:mod:`graspopt.model.workers`); its fields are made when
first read.

The forward kinematics is the compiled one of :mod:`graspopt.model.kinematics` (the same tape
as the batch :func:`~graspopt.contact.fingertips.contact_frames`), so one configuration equals
its row of a batch bit for bit; against Pinocchio's placements with
:func:`~graspopt.contact.cones.pair_equilibrium` it agrees to round-off
(``tests/contact/test_pair_fk.py``).
"""

from __future__ import annotations

import threading
import weakref
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..model.hand import Hand
from . import lines
from .cones import _NEG_TINY, MIN_LINE_LENGTH, PairEquilibrium, _short_line, friction_angle
from .fingertips import hand_tape
from .frames import ContactFrame
from .materials import SoftContact

__all__ = ["Prepared", "build", "keep", "kept", "one_pair"]

_SHORTEST = MIN_LINE_LENGTH**2


def _view(start: int, stop: int, shape: tuple[int, ...] | None = None, flags: bool = False):  # noqa: ANN202
    def make(d: dict) -> np.ndarray:
        a = d["_out"][start:stop]
        if flags:
            a = a != 0.0
        elif shape is not None:
            a = a.reshape(shape)
        a.setflags(write=False)
        return a

    return make


#: The fields of one grasp's result, as views of the kernel's output (lines.evaluate_one_fk's layout).
_VIEWS = {
    "points_a": _view(24, 36, (4, 3)),
    "points_b": _view(36, 48, (4, 3)),
    "normal_a": _view(6, 9),
    "normal_b": _view(18, 21),
    "in_cone_a": _view(48, 64, flags=True),
    "in_cone_b": _view(64, 80, flags=True),
    "holding": _view(80, 96, flags=True),
}


class _OnePair(PairEquilibrium):
    """A :class:`PairEquilibrium` of one grasp whose arrays are made from the kernel's output when first read."""

    def __getattr__(self, name: str) -> np.ndarray:
        d = self.__dict__
        if name in _VIEWS:
            value = _VIEWS[name](d)
        elif name == "margin":
            value = np.array(d["_margin"])
        elif name == "holds":
            value = np.array(d["_holds"])
        elif name == "best_line":
            value = np.array(d["_best"], dtype=np.intp)
        else:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        value.setflags(write=False)
        d[name] = value  # two threads may both make it: equal read-only arrays, either is kept
        return value


def one_pair(out: np.ndarray, margin: float, holds: bool, best: int, lam: np.ndarray) -> PairEquilibrium:
    """One grasp's :class:`PairEquilibrium` from :func:`graspopt.contact.lines.evaluate_one_fk`'s output and result."""
    pair = object.__new__(_OnePair)
    fields = {"_out": out, "_margin": margin, "_holds": holds, "_best": best, "friction_angle": lam}
    object.__setattr__(pair, "__dict__", fields)
    return pair


@dataclass(frozen=True, eq=False)
class Prepared:
    """The checked, constant part of ``equilibrium(hand, ·, contact, fingers=names)`` for two fingers.

    It holds no reference to the hand (the cache of a hand's entries goes with the hand).

    Attributes:
        names: The two fingers (A, B).
        contact: The resolved contact.
        tape: The two fingers' kinematics tape (read-only).
        lam: λ = atan μ [rad] (a numpy scalar, as :func:`~graspopt.contact.cones.friction_angle` gives).
        lam_f: λ as a float [rad].
        r: The clearance radius [m].
        nq: The hand's number of coordinates.
        kernel: The compiled :func:`graspopt.contact.lines.evaluate_one_fk`.
        packed: The tape and the kernel's other arguments in one array (:func:`graspopt.contact.lines.packed`).
        packed_kernel: The same kernel on ``packed`` (:func:`graspopt.contact.lines.one_fk_packed_kernel`).
        lean_kernel: Its margin, verdict and best line alone (:func:`graspopt.contact.lines.one_fk_lean_kernel`).
    """

    names: tuple[str, str]
    contact: SoftContact
    tape: np.ndarray
    lam: np.ndarray
    lam_f: float
    r: float
    nq: int
    kernel: Callable = field(repr=False)  # lines.evaluate_one_fk compiled
    packed: np.ndarray | None = field(default=None, repr=False)  # lines.packed(tape, λ, r, ...)
    packed_kernel: Callable | None = field(default=None, repr=False)  # lines.one_fk_packed_kernel()
    lean_kernel: Callable | None = field(default=None, repr=False)  # lines.one_fk_lean_kernel()

    def one(self, q: np.ndarray) -> tuple[bool, float, PairEquilibrium] | None:
        """``(holds, margin [rad], pair)`` at one configuration, a float array ``(nq,)``; None if it is not finite."""
        out = np.empty(96)
        bad, x, h, bi = self.kernel(self.tape, q, self.lam_f, self.r, _SHORTEST, _NEG_TINY, out)
        if bad == -2:
            return None
        if bad >= 0:
            raise self._short(out, bad)
        return h, x, one_pair(out, x, h, bi, self.lam)

    def _short(self, out: np.ndarray, line: int) -> Exception:
        a, b = out[:12].reshape(4, 3), out[12:24].reshape(4, 3)  # rows c, t1, n, t2
        fa, fb = (ContactFrame._trusted(f[0], f[2], f[1], f[3]) for f in (a, b))
        return _short_line(fa, fb, np.array([self.r]), (), line, 0)

    def batch(self, q: np.ndarray, threads: int | None = None) -> PairEquilibrium:
        """The pair result for a checked batch ``q`` ``(N, nq)`` [rad].

        Margin, holds and best line are computed now; the other fields on first access, by
        the same kernel on a private copy of ``q`` (the same numbers). ``threads``: see
        :func:`graspopt.contact.lines.evaluate_fk` (default: every usable CPU; 1: one chunk on
        the calling thread), for the lazy fields too.
        """
        q = np.array(q, dtype=float)  # private: the lazy fields read it later
        q.setflags(write=False)
        out = self._kernel(q, False, threads)
        pair = object.__new__(_BatchPair)
        margin, holds, best = out
        friction = np.full(q.shape[0], self.lam_f)
        for a in (margin, holds, best, friction):
            a.setflags(write=False)
        pair.__dict__.update(
            margin=margin, holds=holds, best_line=best, friction_angle=friction, _redo=(self, q, threads)
        )
        return pair

    def _kernel(self, q: np.ndarray, full: bool, threads: int | None) -> tuple[np.ndarray, ...]:
        out = lines.evaluate_fk(self.tape, q, self.lam_f, self.r, _SHORTEST, _NEG_TINY, full, threads)
        if len(out) == 2:
            raise _short_line(*contact_frames_of(self, q), np.array([self.r]), (q.shape[0],), *out)
        return out


class _BatchPair(PairEquilibrium):
    """A batch :class:`PairEquilibrium` whose points, normals and line flags are computed when first read."""

    def __getattr__(self, name: str) -> np.ndarray:
        if name not in _LAZY_BATCH:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        d = self.__dict__
        p, q, threads = d["_redo"]
        out = p._kernel(q, True, threads)[3:]
        normals, pa, pb, in_a, in_b, holding = out
        for a in out:
            a.setflags(write=False)
        # two threads may both compute them: equal read-only arrays, either set is kept
        d.update(normal_a=normals[0], normal_b=normals[1], points_a=pa, points_b=pb)
        d.update(in_cone_a=in_a, in_cone_b=in_b, holding=holding)
        return d[name]


_LAZY_BATCH = frozenset({"normal_a", "normal_b", "points_a", "points_b", "in_cone_a", "in_cone_b", "holding"})


def contact_frames_of(p: Prepared, q: np.ndarray) -> tuple[ContactFrame, ContactFrame]:
    """The two contact frames at a checked batch ``q`` (for an error message)."""
    from ..model.kinematics import frames

    cols = frames(p.tape, q)
    return tuple(ContactFrame._trusted(*(c[k].T for k in (0, 2, 1, 3))) for c in cols)  # type: ignore[return-value]


#: Per hand, by ``id(hand)``: (a weak reference to the hand, {(fingers, material): what the
#: caller built}); an entry goes with its hand. Read without a lock (a plain dict: 0.1 µs,
#: against 0.3 µs through a WeakKeyDictionary), written under it; at most _KEEP entries a hand
#: (cleared when full: a caller that makes a new material object for every call must not
#: grow it without bound). The lock is re-entrant: a hand's weak-reference callback takes it,
#: and a hand can die inside :func:`keep` itself (the cyclic collector runs at any allocation).
_KEEP = 64
_CACHE: dict[int, tuple[weakref.ref, dict]] = {}
_LOCK = threading.RLock()


def kept(hand: Hand, key: tuple) -> tuple | None:
    """What :func:`keep` kept for ``hand`` under ``key`` (the call's fingers and material), or None."""
    entry = _CACHE.get(id(hand))
    if entry is not None and entry[0]() is hand:
        return entry[1].get(key)
    return None


def keep(hand: Hand, key: tuple, p: tuple) -> tuple:
    """Keep ``p`` for ``hand`` under ``key``; returns what is kept (another thread's, if it was first)."""
    hid = id(hand)
    with _LOCK:
        entry = _CACHE.get(hid)
        if entry is None or entry[0]() is not hand:
            entry = _CACHE[hid] = (weakref.ref(hand, _forget(hid)), {})
        kept = entry[1]
        if len(kept) >= _KEEP:
            kept.clear()
        return kept.setdefault(key, p)


def _forget(hid: int) -> Callable[[weakref.ref], None]:
    """The callback that drops a dead hand's entry (only its own: the id may be another hand's later)."""
    cache, lock = _CACHE, _LOCK  # its own references: a hand may outlive the module's globals at exit

    def forget(ref: weakref.ref) -> None:
        with lock:
            entry = cache.get(hid)
            if entry is not None and entry[0] is ref:
                del cache[hid]

    return forget


def build(hand: Hand, names: tuple[str, str], contact: SoftContact) -> Prepared:
    """A :class:`Prepared` from checked arguments (the kernel compiled or loaded from the cache now)."""
    lam = friction_angle(contact.friction_coefficient)
    r = float(contact.clearance_radius)
    tape = hand_tape(hand, names)
    kernels = lines.one_fk_kernel(), lines.one_fk_packed_kernel(), lines.one_fk_lean_kernel()
    packed = lines.packed(tape, float(lam), r, _SHORTEST, _NEG_TINY)
    return Prepared(names, contact, tape, lam, float(lam), r, hand.nq, kernels[0], packed, *kernels[1:])
