"""Built :class:`~graspopt.solvers.nlp.step.StepProblem` s kept for reuse (build once per grasp and contact).

Building a step problem (CasADi expressions, the solver's set-up) cost about 35 ms (24 ms
since the solvers are built on first use); the 24 paper tasks rebuilt 6 distinct problems 24
times, 43 % of their run. :func:`borrow` hands out
a problem built for the same inputs before, or builds one; :func:`give_back` returns it for
the next caller.

The key is what a built problem depends on: the hand (by identity: a hand is immutable), the
grasp's fingers, configuration ``q`` and β values (the cone lines, the position scaling and
the default β targets are read from them; its object and contacts are not used), the
contact's r and μ, and the constructor's options. A returned problem's warm-start state is
reset (:meth:`~graspopt.solvers.nlp.program._Program.reset`), so that a borrowed problem
answers exactly as a new one (``tests/solvers/test_nlp_cache.py``).

Threads: a problem is lent to one caller at a time (CasADi solvers keep state during a
solve); two threads planning the same grasp at once get two problems. At most
:data:`MAX_IDLE` idle problems are kept in all, the least recently returned going first; an
idle problem keeps its hand alive (it refers to it), so the bound is also the bound on the
hands kept, and a key's ``id(hand)`` cannot be reused while its entry exists.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from typing import Any

from ...contact.materials import SoftContact
from ...errors import InvalidInput
from ...model.grasp import Grasp
from ...model.hand import Hand
from .step import StepProblem

__all__ = ["MAX_IDLE", "borrow", "give_back"]

#: Idle problems kept (each holds a few MB of CasADi functions).
MAX_IDLE = 32

_LOCK = threading.Lock()
_IDLE: OrderedDict[tuple, list[StepProblem]] = OrderedDict()


def _key(hand: Hand, grasp: Grasp, contact: SoftContact, options: dict[str, Any]) -> tuple:
    try:
        opts = tuple(sorted((k, tuple(sorted(v.items())) if isinstance(v, dict) else v) for k, v in options.items()))
        hash(opts)
    except TypeError as exc:
        raise InvalidInput(f"StepProblem options: expected hashable values to key the cache, got {options!r}") from exc
    return (
        id(hand),
        grasp.fingers,
        grasp.q.tobytes(),
        tuple(float(grasp.betas[f]) for f in grasp.fingers),
        float(contact.clearance_radius),
        float(contact.friction_coefficient),
        opts,
    )


def borrow(hand: Hand, grasp: Grasp, contact: SoftContact, **options: Any) -> StepProblem:
    """A :class:`StepProblem` for ``(hand, grasp, contact, **options)``: an idle one, or a new one.

    Give it back with :func:`give_back` when done; one not given back is simply not reused.
    """
    if not isinstance(grasp, Grasp) or not isinstance(contact, SoftContact):
        return StepProblem(hand, grasp, contact, **options)  # raises the documented InvalidInput
    key = _key(hand, grasp, contact, options)
    with _LOCK:
        stack = _IDLE.get(key)
        if stack:
            problem = stack.pop()
            if not stack:
                del _IDLE[key]
            return problem
    problem = StepProblem(hand, grasp, contact, **options)
    problem._cache_key = key  # noqa: SLF001 - set here, read by give_back
    return problem


def give_back(problem: StepProblem) -> None:
    """Return a borrowed problem for reuse (its warm-start state is reset)."""
    key = getattr(problem, "_cache_key", None)
    if key is None:
        return
    problem.reset()
    with _LOCK:
        _IDLE.setdefault(key, []).append(problem)
        _IDLE.move_to_end(key)
        while sum(len(v) for v in _IDLE.values()) > MAX_IDLE:
            oldest = next(iter(_IDLE))
            _IDLE[oldest].pop(0)
            if not _IDLE[oldest]:
                del _IDLE[oldest]
