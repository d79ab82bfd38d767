"""CasADi functions evaluated on numpy arrays, without DM conversions (:class:`Buffered`).

``Function.call`` on DM arguments costs 13–25 µs of Python and SWIG per call on the shared
2-core machine, and converting a numpy vector to a DM another 15–40 µs; CasADi's
``Function.buffer()`` evaluates the same function on memory it is given (measured: 0.5 µs a
call for a small function). The numbers are the same: the same virtual machine runs the same
instructions (``tests/solvers/test_nlp_newton.py`` compares them bit for bit).

Threads: a buffer is one evaluation's memory, so each thread gets its own (threading.local),
like :meth:`graspopt.model.hand.Hand.data`.
"""

from __future__ import annotations

import threading

import casadi as ca
import numpy as np

__all__ = ["Buffered"]


class Buffered:
    """A CasADi function evaluated through per-thread numpy buffers.

    Every input and output must be dense (build outputs with ``ca.densify``); inputs are
    copied into the buffers, outputs are returned as new arrays (column-major for matrices,
    as CasADi stores them).

    Args:
        fn: The function.
    """

    def __init__(self, fn: ca.Function) -> None:
        for i in range(fn.n_in()):
            if not fn.sparsity_in(i).is_dense():
                raise ValueError(f"{fn.name()}: input {i} is sparse; expected dense inputs")
        for i in range(fn.n_out()):
            if not fn.sparsity_out(i).is_dense():
                raise ValueError(f"{fn.name()}: output {i} is sparse; expected dense outputs (ca.densify)")
        self.function = fn
        self._n_in = [fn.nnz_in(i) for i in range(fn.n_in())]
        self._n_out = [fn.nnz_out(i) for i in range(fn.n_out())]
        self._local = threading.local()

    def slots(self) -> tuple[object, list[np.ndarray], list[np.ndarray]]:
        """This thread's (evaluate, input arrays, output arrays): write inputs, call, read outputs."""
        s = getattr(self._local, "slots", None)
        if s is None:
            buf, evaluate = self.function.buffer()
            ins = [np.zeros(n) for n in self._n_in]
            outs = [np.zeros(n) for n in self._n_out]
            for i, a in enumerate(ins):
                buf.set_arg(i, memoryview(a))
            for i, a in enumerate(outs):
                buf.set_res(i, memoryview(a))
            # buf owns the pointers to the arrays: keep all three alive together
            s = self._local.slots = (evaluate, ins, outs, buf)
        return s[0], s[1], s[2]

    def __call__(self, *args: object) -> list[np.ndarray]:
        """Evaluate at ``args`` (array-likes of the inputs' sizes); return copies of the outputs."""
        evaluate, ins, outs = self.slots()
        for a, v in zip(ins, args, strict=True):
            a[:] = v
        evaluate()
        return [o.copy() for o in outs]
