"""The batched simplex of :mod:`graspopt.contact.wrench_lp` against scipy's HiGHS ``linprog``."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from graspopt.contact.wrench_lp import solve


def problems(seed: int, count: int, rows: int, cols: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Equilibrium-like LPs: six free rows, a scale row and a bound row; half of them shifted so
    that no positive combination solves them (infeasible), the rest degenerate (b = 0 rows)."""
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(count, rows, cols))
    a[:, 6:] = np.abs(a[:, 6:])
    b = np.zeros((count, rows))
    b[:, 6] = 1.0
    b[:, 7:] = rng.uniform(0.5, 2.0, (count, rows - 7))
    a[count // 2 :, :6] += 1.5 * rng.normal(size=(count - count // 2, 6, 1))
    c = rng.normal(size=(count, cols)) + 0.5
    return a, b, c


@pytest.mark.parametrize("seed", [0, 1])
def test_feasibility_and_optimum_match_linprog(seed: int) -> None:
    a, b, c = problems(seed, 120, 9, 60)
    res = solve(a, b, c)
    plain = solve(a, b)
    assert res.solved.all() and plain.solved.all()
    seen = set()
    for k in range(len(a)):
        ref = linprog(c[k], A_eq=a[k], b_eq=b[k], bounds=(0, None), method="highs")
        assert ref.status in (0, 2)  # optimal or infeasible (these LPs are bounded)
        assert bool(res.feasible[k]) == bool(plain.feasible[k]) == (ref.status == 0)
        seen.add(ref.status)
        if ref.status == 0:
            np.testing.assert_allclose(a[k] @ res.x[k], b[k], atol=1e-9)
            np.testing.assert_allclose(a[k] @ plain.x[k], b[k], atol=1e-9)
            assert res.value[k] == pytest.approx(ref.fun, rel=1e-9, abs=1e-9)
            assert (res.x[k] >= 0).all()
        else:  # the multipliers are a Farkas certificate: y · A_j <= 0 for all j, y · b > 0
            y = res.y[k]
            assert (y @ a[k]).max() <= 1e-9 and y @ b[k] > 1e-9 and res.value[k] > 0
    assert seen == {0, 2}


def test_degenerate_homogeneous_rows_end() -> None:
    """b = (0, ..., 0, 1) with many columns on each side of the origin: Bland's rule after
    Dantzig's ends every problem (no cycling), and x balances."""
    rng = np.random.default_rng(5)
    a = np.concatenate([rng.normal(size=(50, 6, 200)), np.ones((50, 1, 200))], axis=1)
    b = np.zeros((50, 7))
    b[:, 6] = 1.0
    res = solve(a, b)
    assert res.solved.all() and res.feasible.all()
    np.testing.assert_allclose(np.einsum("brm,bm->br", a, res.x), b, atol=1e-9)
