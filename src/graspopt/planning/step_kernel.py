"""A two-finger plan step in one compiled call (numba): closed form, FK, β, θ1 domain, equilibrium.

:class:`CompiledSteps` prepares once per plan, as one array of constants, what
:class:`~graspopt.planning.stepping.PlanSteps` and :class:`~graspopt.contact.equilibrium.PairAfterFK`
compute step by step; each step is then one call of the compiled kernel (:func:`_kernel`),
which writes into an array the step owns:

- per finger the reach branch of the previous θ1 (:func:`graspopt.planning.stepping.reach_of`),
  ω keeping β (:func:`graspopt.model.grasp.omega_keeping_beta`) and the closed form's scalar
  core (:func:`graspopt.solvers.closed_form_core.solve_at`, nearest the previous configuration
  clipped to the limits): the functions the Python step runs;
- one forward-kinematics pass at the new q over the two fingers' tape
  (:func:`graspopt.contact.fingertips.hand_tape`, :func:`graspopt.model.kinematics.frame_columns_at`),
  the closed form's FK check from its contact points, β from the same frames
  (:func:`graspopt.model.grasp.beta_parts`) and θ1 in its analytic sub domain;
- the pair's 16 lines (:func:`graspopt.contact.lines.grasp_lines`, laid out as
  :func:`graspopt.contact.lines.evaluate_one_fk` lays them out).

The targets and the COM of a step are :meth:`PlanSteps.at`'s (numpy, as the reference path
and the NLP have them: a plan's q is then main's bit for bit, also where an uncertified NLP
step would amplify a last-bit change of a target).

The step's record (:class:`~graspopt.planning.planner.PlanStep` and its
:class:`~graspopt.contact.equilibrium.GraspEquilibrium`) is made from the kernel's array when
a field is first read. A step the kernel does not finish (a
target out of reach, every branch outside the limits, an FK check that fails, ω outside
[−π, π], β undefined, a short line) gives None: the planner then runs it again by the
reference Python path, which gives the same result or raises today's error, message for
message.

The CasADi step runs the kernel's second half (:meth:`CompiledSteps.record`: FK, β, θ1 and
the 16 lines at the solver's q). Three or more fingers, a load, or a finger that is not exact
(polished on the true model) keep the reference path.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from types import MappingProxyType

import numpy as np

from ..contact import lines
from ..contact.cones import _NEG_TINY, MIN_LINE_LENGTH, friction_angle
from ..contact.equilibrium import GraspEquilibrium
from ..contact.fingertips import hand_tape
from ..contact.materials import SoftContact
from ..contact.pair_fk import one_pair
from ..model import grasp as grasp_model
from ..model import kinematics
from ..model.grasp import COINCIDENT_COM, beta_parts, omega_keeping_beta
from ..model.jit import Kernel, source_stamp
from ..model.kinematics import COLUMNS, frame_columns_at
from ..solvers import closed_form_core as core
from ..solvers.closed_form_core import AXES, BASE, BRANCH, Q_IDX, SOLVED, Q, centre_at, remainder_2pi, solve_at
from ..solvers.polish import FK_TOLERANCE
from . import stepping
from .domain import CONTAINS_TOLERANCE
from .stepping import PlanSteps, reach_of

__all__ = ["CompiledSteps"]

# ---------------------------------------------------------------- the constants' layout
#: The plan's: the COM at the start and the translation [m], λ = atan μ [rad], r [m], the
#: shortest line² [m²], the margin of a failing grasp whose margin rounded to >= 0,
#: FK_TOLERANCE [m], COINCIDENT_COM [m].
G_COM0, G_T, G_LAM, G_R, G_SHORTEST, G_NEG_TINY, G_FK_TOL, G_COINCIDENT = 0, 3, 6, 7, 8, 9, 10, 11
HEAD = 12
#: Per finger (from HEAD + f * FINGER): β at the start [rad]; its θ1 domain (1.0 if it has
#: one, θ1's column, θ1 at the start, sub lo − tol, sub hi + tol: Theta1Domain.sub_contains);
#: the closed form's constants (closed_form_core.constants; zeros when the kernel only records).
F_BETA, F_DOMAIN, F_CORE = 0, 1, 6
FINGER = F_CORE + core.SIZE

# ---------------------------------------------------------------- the output's layout
#: The pair's 96 numbers (lines.evaluate_one_fk's layout: A's columns c, t1, n, t2, B's, the
#: interval points, the line flags), then the COM [m] and the two targets [m] (the caller
#: writes R (c1 − m1) there, :func:`targets_at` the rest),
#: β − β at the start [rad], (reach, elbow) per finger, θ1 in its sub domain per finger (1.0,
#: 0.0, or -1.0: no domain), then q [rad].
O_COM, O_TARGETS, O_BETA, O_BRANCH, O_DOMAIN, O_Q = 96, 99, 105, 107, 111, 113

#: The kernel's statuses: the step done, or why the reference path must run it.
OK, NEEDS_PYTHON, UNREACHABLE, OUTSIDE, FK_FAILED, BETA_UNDEFINED, SHORT_LINE = 0, 1, 2, 3, 4, 5, 6


# ---------------------------------------------------------------- plain Python, compiled into the kernel


def targets_at(k, s, targets, out):  # noqa: ANN001, ANN201
    """The COM at the fraction ``s`` into ``out``; if ``targets``, the targets from the ``R (c1 − m1)`` there.

    :meth:`PlanSteps.at`'s elementwise arithmetic (``t = T s``, ``m + t``, ``(m + R (c1 − m1)) + t``),
    the same bits; the rotated vectors are numpy's (one BLAS product each, as the reference path's).
    """
    t0, t1, t2 = k[G_T] * s, k[G_T + 1] * s, k[G_T + 2] * s
    m0, m1, m2 = k[G_COM0], k[G_COM0 + 1], k[G_COM0 + 2]
    out[O_COM], out[O_COM + 1], out[O_COM + 2] = m0 + t0, m1 + t1, m2 + t2
    if not targets:
        return
    for o in range(O_TARGETS, O_TARGETS + 6, 3):
        out[o] = (m0 + out[o]) + t0
        out[o + 1] = (m1 + out[o + 1]) + t1
        out[o + 2] = (m2 + out[o + 2]) + t2


def solve_finger(k, f, q_prev, scratch, out):  # noqa: ANN001, ANN201
    """Finger ``f``'s closed form for its target in ``out`` from ``q_prev`` [rad], into ``out[O_Q:]`` and its branch.

    The reach branch of the previous θ1, ω keeping β, the centre (``q_prev`` clipped to the
    limits) and the closed form's core (``scratch``: its outputs), as :meth:`PlanSteps.closed_form`
    does. Returns OK, NEEDS_PYTHON (ω outside [−π, π]: the exact reduction,
    :func:`graspopt.checks.reduce_angle`, is Python's), UNREACHABLE or OUTSIDE.
    """
    b = HEAD + f * FINGER
    kc = k[b + F_CORE : b + FINGER]
    a = AXES
    axes = ((kc[a], kc[a + 1], kc[a + 2]), (kc[a + 3], kc[a + 4], kc[a + 5]), (kc[a + 6], kc[a + 7], kc[a + 8]))
    base = (kc[BASE], kc[BASE + 1], kc[BASE + 2])
    o = O_TARGETS + 3 * f
    c = (out[o], out[o + 1], out[o + 2])
    m = (out[O_COM], out[O_COM + 1], out[O_COM + 2])
    i0, i1, i2, i3 = int(kc[Q_IDX]), int(kc[Q_IDX + 1]), int(kc[Q_IDX + 2]), int(kc[Q_IDX + 3])
    reach = reach_of(axes, base, c, q_prev[i0])  # θ1 continuity
    omega = omega_keeping_beta(axes, base, c, m, k[b + F_BETA], reach)
    if not -math.pi <= omega <= math.pi:
        return NEEDS_PYTHON
    c0, c1, c2, c3 = centre_at(kc, q_prev[i0], q_prev[i1], q_prev[i2], q_prev[i3])
    status = solve_at(kc, c[0], c[1], c[2], omega, c0, c1, c2, c3, True, scratch, 0)
    if status != SOLVED:
        return UNREACHABLE if status == core.UNREACHABLE else OUTSIDE
    out[O_Q + i0], out[O_Q + i1] = scratch[Q], scratch[Q + 1]
    out[O_Q + i2], out[O_Q + i3] = scratch[Q + 2], scratch[Q + 3]
    branch = int(scratch[BRANCH])  # into BRANCHES: (+1, +1), (+1, −1), (−1, +1), (−1, −1)
    out[O_BRANCH + 2 * f] = 1.0 if branch < 2 else -1.0
    out[O_BRANCH + 2 * f + 1] = 1.0 if branch % 2 == 0 else -1.0
    return OK


def record_at(k, tape, q, check, out):  # noqa: ANN001, ANN201
    """FK of both fingers at ``q`` [rad], the FK check (if ``check``), β, θ1 in its domain, the 16 lines: into ``out``.

    Returns ``(status, finger or line, margin [rad], holds, best line)``.
    """
    q2 = np.empty((1, q.shape[0]))  # one row of a batch, as the FK helpers read it
    for i in range(q.shape[0]):
        q2[0, i] = q[i]
    s0 = 0
    while tape[s0, 0] != COLUMNS:
        s0 += 1
    s1 = s0 + 1
    while tape[s1, 0] != COLUMNS:
        s1 += 1
    a = frame_columns_at(tape, 0, s0, q2, 0)  # columns c, t1 (= d), n, t2
    b = frame_columns_at(tape, s0 + 1, s1, q2, 0)
    for i in range(12):
        out[i] = a[i]
        out[12 + i] = b[i]
    m = (out[O_COM], out[O_COM + 1], out[O_COM + 2])
    for f in range(2):
        o = 12 * f
        c = (out[o], out[o + 1], out[o + 2])
        if check:  # the closed form's FK check (graspopt.solvers.polish.check): the contact on its target
            t = O_TARGETS + 3 * f
            e0, e1, e2 = c[0] - out[t], c[1] - out[t + 1], c[2] - out[t + 2]
            if not math.sqrt(e0 * e0 + e1 * e1 + e2 * e2) <= k[G_FK_TOL]:
                return FK_FAILED, f, 0.0, False, 0
        length, beta = beta_parts(c, (out[o + 3], out[o + 4], out[o + 5]), (out[o + 6], out[o + 7], out[o + 8]), m)
        if length < k[G_COINCIDENT]:
            return BETA_UNDEFINED, f, 0.0, False, 0
        d = HEAD + f * FINGER
        out[O_BETA + f] = remainder_2pi(beta - k[d + F_BETA])  # math.remainder(·, 2π), bit for bit
        if k[d + F_DOMAIN] != 0.0:
            delta = q[int(k[d + F_DOMAIN + 1])] - k[d + F_DOMAIN + 2]
            out[O_DOMAIN + f] = 1.0 if k[d + F_DOMAIN + 3] <= delta <= k[d + F_DOMAIN + 4] else 0.0
        else:
            out[O_DOMAIN + f] = -1.0
    bad, x, h, bi = lines.grasp_lines(
        (a[0], a[1], a[2]), (a[3], a[4], a[5]), (a[9], a[10], a[11]), (a[6], a[7], a[8]),
        (b[0], b[1], b[2]), (b[3], b[4], b[5]), (b[9], b[10], b[11]), (b[6], b[7], b[8]),
        k[G_LAM], k[G_R], k[G_SHORTEST], k[G_NEG_TINY], out[24:36], out[36:48], out[48:64], out[64:80], out[80:96],
    )  # fmt: skip
    if bad >= 0:
        return SHORT_LINE, bad, 0.0, False, 0
    return OK, -1, x, h, bi


def _kernel(stamp: int):  # noqa: ANN202
    """The step's kernel; ``stamp`` (:func:`~graspopt.model.jit.source_stamp`) keys numba's cache to its helpers."""

    def step(k, tape, q, s, solve, out):  # noqa: ANN001, ANN202
        """One step at the fraction ``s``: solved from ``q`` (``solve``; R (c1 − m1) in ``out``), or recorded at ``q``.

        Writes ``out`` (the layout above); returns ``(status, finger or line, margin, holds, best line)``.
        """
        if stamp < 0:  # never: the stamp is >= 0 (it only keys numba's cache)
            return NEEDS_PYTHON, -1, 0.0, False, 0
        nq = q.shape[0]
        for i in range(nq):
            out[O_Q + i] = q[i]
        targets_at(k, s, solve, out)  # the NLP's step: its targets are the caller's
        if solve:
            scratch = np.empty(core.OUT)
            for f in range(2):
                status = solve_finger(k, f, q, scratch, out)
                if status != OK:
                    return status, f, 0.0, False, 0
        return record_at(k, tape, out[O_Q : O_Q + nq], solve, out)

    return step


def _signature():  # noqa: ANN202
    from numba import types as t

    k = t.Array(t.float64, 1, "C", readonly=True)
    tape = t.Array(t.float64, 2, "C", readonly=True)
    result = t.Tuple((t.int64, t.int64, t.float64, t.boolean, t.int64))
    return result(k, tape, t.Array(t.float64, 1, "A", readonly=True), t.float64, t.boolean, t.float64[::1])


_HELPERS = (
    targets_at,
    solve_finger,
    record_at,
    reach_of,
    omega_keeping_beta,
    beta_parts,
    lines.grasp_lines,
    *core.HELPERS,  # the closed form's core and the kinematics helpers
)
#: The kernel (compiled, or loaded from numba's cache, on first use).
KERNEL = Kernel(_kernel(source_stamp([kinematics, lines, grasp_model, core, stepping])), _signature, _HELPERS)


# ---------------------------------------------------------------- the records


_LAZY = frozenset({"com", "targets", "contacts", "beta_error", "branch", "equilibrium", "theta1_in_domain"})


class _Lazy:
    """Mixin of a plan step whose fields are made from the kernel's output when first read."""

    def __getattr__(self, name: str) -> object:
        d = self.__dict__
        if name not in _LAZY or "_out" not in d:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        value = d["_steps"].field(name, d)
        d[name] = value  # two threads may both make it: equal values, either is kept
        return value


_CLASSES: dict[type, type] = {}


def _lazy_class(record: type) -> type:
    """The lazy subclass of the record class ``record`` (one per class)."""
    cls = _CLASSES.get(record)
    if cls is None:
        cls = _CLASSES.setdefault(record, type(record.__name__, (_Lazy, record), {"__module__": record.__module__}))
    return cls


class CompiledSteps:
    """A plan's two-finger steps by the compiled kernel, its constants prepared once.

    Args:
        kit: The plan's :class:`PlanSteps` (hand, grasp, displacement, domains).
        contact: The soft contact (r, μ).
        record: The plan step's class (:class:`~graspopt.planning.planner.PlanStep`).
        solve: Whether the kernel solves the steps (closed form, every finger exact) or only
            records them (CasADi).
    """

    def __init__(self, kit: PlanSteps, contact: SoftContact, record: type, solve: bool) -> None:
        self.kit = kit
        self.names = kit.names
        self.relative = kit.relative0
        self.contact = contact
        self.lam = friction_angle(contact.friction_coefficient)
        self.step_class = _lazy_class(record)
        k = np.zeros(HEAD + 2 * FINGER)
        k[G_COM0 : G_COM0 + 3], k[G_T : G_T + 3] = kit.com0, kit.translation
        k[G_LAM], k[G_R] = float(self.lam), float(contact.clearance_radius)
        k[G_SHORTEST], k[G_NEG_TINY] = MIN_LINE_LENGTH**2, _NEG_TINY
        k[G_FK_TOL], k[G_COINCIDENT] = FK_TOLERANCE, COINCIDENT_COM
        domains = {name: (j, start, d) for name, j, start, d in kit.domains}
        for f, name in enumerate(kit.names):
            b = HEAD + f * FINGER
            k[b + F_BETA] = kit.betas[f]
            if solve:  # the finger's closed-form constants (finger_solver's, closed_form_core.constants)
                k[b + F_CORE : b + FINGER] = kit.solvers[f].k
            if name in domains:
                j, start, d = domains[name]
                k[b + F_DOMAIN : b + F_DOMAIN + 3] = 1.0, j, start
                if d.sub is not None:  # sub_contains's bounds with its tolerance: the same two sums
                    k[b + F_DOMAIN + 3], k[b + F_DOMAIN + 4] = (
                        d.sub[0] - CONTAINS_TOLERANCE,
                        d.sub[1] + CONTAINS_TOLERANCE,
                    )
                else:  # empty: nothing is inside
                    k[b + F_DOMAIN + 3], k[b + F_DOMAIN + 4] = math.inf, -math.inf
        k.setflags(write=False)
        self.k = k
        self.tape = hand_tape(kit.hand, self.names)
        self.domain_names = tuple(name for name, _, _, _ in kit.domains)
        self.size = O_Q + kit.hand.nq
        self.kernel = KERNEL.get()

    @staticmethod
    def applies(kit: PlanSteps, wrench: object, solve: bool) -> bool:
        """Whether the kernel can take the plan's steps: two fingers, no load, and (to solve) every finger exact."""
        return wrench is None and len(kit.names) == 2 and (not solve or all(s.exact for s in kit.solvers))

    def step(self, index: int, s: float, q_prev: np.ndarray) -> object | None:
        """The closed-form step at the fraction ``s`` from ``q_prev`` [rad], or None: the reference path must run it."""
        out = np.empty(self.size)
        rotation = self.kit.rotation_at(s)
        out[O_TARGETS : O_TARGETS + 3] = rotation.dot(self.relative[0])  # the reference path's products
        out[O_TARGETS + 3 : O_TARGETS + 6] = rotation.dot(self.relative[1])
        status, _, x, h, bi = self.kernel(self.k, self.tape, q_prev, s, True, out)
        if status != OK:
            return None
        return self._record(index, s, out[O_Q:], None, None, None, out, (x, h, bi), "fixed-beta")

    def record(
        self, index: int, s: float, q: np.ndarray, com: np.ndarray, targets: dict[str, np.ndarray], rule: str
    ) -> object | None:
        """The record of a step the NLP solved (``q`` [rad] at the fraction ``s``), or None: the reference path.

        ``com`` and ``targets`` [m] are the step's (:meth:`PlanSteps.at`); the kernel's COM at
        ``s`` is the same arithmetic, bit for bit.
        """
        out = np.empty(self.size)
        status, _, x, h, bi = self.kernel(self.k, self.tape, q, s, False, out)
        if status != OK:
            return None
        return self._record(index, s, q, com, targets, dict.fromkeys(self.names), out, (x, h, bi), rule)

    def _record(self, index, s, q, com, targets, branch, out, verdict, rule):  # noqa: ANN001, ANN202, PLR0913
        step = object.__new__(self.step_class)
        d = step.__dict__
        d.update(index=index, fraction=s, q=q, redundancy=rule, _out=out, _steps=self, _eq=verdict)
        if branch is not None:  # the NLP's step: its own COM and targets
            d.update(com=com, targets=MappingProxyType(targets), branch=MappingProxyType(branch))
        return step

    def field(self, name: str, d: Mapping) -> object:
        """A lazy step's field ``name`` from its kernel output (``d``: the step's ``__dict__``)."""
        names, out = self.names, d["_out"]
        if name == "com":
            return out[O_COM : O_COM + 3].copy()
        if name == "targets":
            t = O_TARGETS
            return MappingProxyType({f: out[t + 3 * i : t + 3 * i + 3].copy() for i, f in enumerate(names)})
        if name == "contacts":
            return MappingProxyType({f: out[12 * i : 12 * i + 3].copy() for i, f in enumerate(names)})
        if name == "beta_error":
            return MappingProxyType({f: float(out[O_BETA + i]) for i, f in enumerate(names)})
        if name == "branch":
            b = out[O_BRANCH : O_BRANCH + 4].tolist()
            return MappingProxyType({f: (int(b[2 * i]), int(b[2 * i + 1])) for i, f in enumerate(names)})
        if name == "theta1_in_domain":
            flags = dict(zip(names, out[O_DOMAIN : O_DOMAIN + 2].tolist(), strict=True))
            return MappingProxyType({f: flags[f] == 1.0 for f in self.domain_names})
        x, h, bi = d["_eq"]  # the equilibrium: the pair's arrays are views of the kernel's output
        return GraspEquilibrium._trusted(names, self.contact, h, x, one_pair(out, x, h, bi, self.lam))
