"""Newton's method on a square step: the same optimum as IPOPT's, for a tenth of the time.

**Why it is the same optimum.** With β fixed and four joints a finger, the step's equalities
(3 position rows and 1 β row per finger) are as many as its unknowns, so near a regular
point (its Jacobian J non-singular) the feasible set is the single point where the
equalities vanish, the root x*. Where x* also meets the inequalities (joint limits, the
equilibrium row) strictly, it is a strict local minimum of the NLP and a KKT point (the
inequality multipliers are 0, the equality ones ``J⁻ᵀ ∇f``): the point IPOPT converges to
from a start in its basin. IPOPT reaches it to its tolerance (``tol`` 1e-12); Newton's
method on the equalities alone, from the same start, reaches it to round-off. Measured
against the closed form (the exact answer of a paper-structured finger) along the paper's
task d: IPOPT 2.7e-15 rad, Newton 1.1e-15 rad, the two 3.7e-15 rad apart
(``studies/bench_nlp.py`` prints both over its trajectories).

**When it is used** (:meth:`graspopt.solvers.nlp.program._Program._run`): IPOPT problems
whose equalities are square (``newton=True``, the default). Its answer is kept only when the
iteration converged (a step below :data:`STEP_TOLERANCE`) within :data:`MAX_ITERATIONS`, the
root is inside the bounds and meets every inequality row as the solver sees it, every
constraint is met to the problem's tolerance, and none of the restart conditions holds
(:mod:`graspopt.solvers.nlp.program`: a move beyond ``RESTART_MOVE``, a fold near or
crossed). Otherwise the step is solved exactly as without it (IPOPT, then the restarts), so
Newton never picks a branch IPOPT would not.

**Cost** (prototype, two fingers, the paper's step): one iteration is one evaluation of the
equalities and their Jacobian and a QR solve of the 8 × 8 system inside one CasADi
function (:func:`step_function`), evaluated on numpy buffers (:class:`~.numeric.Buffered`):
~10 µs; 3–4 iterations from the previous configuration.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from .numeric import Buffered

__all__ = ["MAX_ITERATIONS", "STATUS", "STEP_TOLERANCE", "solve", "step_function"]

#: The status of a step solved by Newton's method (:attr:`StepResult.status`).
STATUS = "newton_converged"

#: The iteration stops after a step whose largest joint change is below this [rad]. Newton
#: converges quadratically near a regular root: the error left after a step of 1e-11 is of
#: the order of its square times the curvature, far below round-off (~1e-16). Measured: the
#: answers are within 1.1e-15 rad of the closed form (module docstring).
STEP_TOLERANCE = 1e-11

#: Most iterations before giving up (then the problem's solver takes the step). A 1 mm / 1°
#: step from the previous configuration takes 3–4.
MAX_ITERATIONS = 8

#: A step larger than this [rad] has left the start's neighbourhood (the restarts' limit,
#: RESTART_MOVE, is 0.08 rad in all): the iteration stops there, unconverged.
_STEP_LIMIT = 1.0


def step_function(x: ca.SX, p: ca.SX, equalities: ca.SX, options: dict) -> Buffered:
    """The Newton step of ``equalities(x, p) = 0`` at (x, p): ``(x − J⁻¹ g, |J⁻¹ g|_∞, Σ J⁻¹ g)``.

    The sum is NaN or infinite when any component of the step is (``norm_inf`` may skip a
    NaN: it is a running ``fmax``).

    Args:
        x: The unknowns (n × 1).
        p: The parameters.
        equalities: n rows in x and p.
        options: Options of the inner SX function (the problem's JIT options).
    """
    jac = ca.jacobian(equalities, x)
    inner = ca.Function("newton_eq", [x, p], [equalities, jac], options)
    xm = ca.MX.sym("x", x.shape[0])
    pm = ca.MX.sym("p", p.shape[0])
    g, j = inner(xm, pm)
    dx = ca.solve(j, g, "qr")
    return Buffered(ca.Function("newton_step", [xm, pm], [xm - dx, ca.norm_inf(dx), ca.sum1(dx)]))


def solve(step: Buffered, x0: np.ndarray, p: np.ndarray) -> tuple[np.ndarray | None, int]:
    """Newton iterations from ``x0``: (the root, iterations), or (None, iterations) when unconverged.

    Args:
        step: :func:`step_function` of the problem.
        x0: The start (n,) [rad].
        p: The parameters of the step.
    """
    evaluate, (x, pa), (x_next, size, total) = step.slots()
    x[:] = x0
    pa[:] = p
    for k in range(1, MAX_ITERATIONS + 1):
        evaluate()
        s = float(size[0])
        if not (s <= _STEP_LIMIT and math.isfinite(float(total[0]))):
            return None, k
        x[:] = x_next
        if s <= STEP_TOLERANCE:
            return x.copy(), k
    return None, MAX_ITERATIONS
