"""The batch equilibrium with FK in chunks on threads, and its lean pass (margin, verdict, best line only).

- threaded (the default) against one chunk on the calling thread (``threads=1``), bit for bit,
  on several hands, joints at limits, straight fingers; the short line named is the same;
- the lean pass's margins (one division a line) against the full pass of the 16 lines on the
  frames of the same FK tape (two divisions a line, flags written), bit for bit, and against
  the 16 lines run in CPython floats on those frames;
- a single call equals its row of a threaded batch bit for bit;
- several threads calling the threaded batch on one hand at once.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import graspopt as go
from graspopt.contact import lines, pair_fk
from graspopt.contact.cones import _NEG_TINY
from graspopt.contact.fingertips import contact_frames, hand_tape
from graspopt.model import workers
from graspopt.model.generator import HandParameters

from helpers import run_threads

N = 3 * lines.CHUNK + 123  # four chunks, the last one short


def _hands() -> dict[str, tuple[go.Hand, tuple[str, str]]]:
    allegro = go.load_hand("allegro-right")
    return {
        "prototype": (go.load_hand("prototype"), ("A", "B")),
        "allegro-right": (allegro, (allegro.fingers[-1].name, allegro.fingers[0].name)),
        "generated (mimic, 3 fingers)": (go.load_hand(HandParameters(n_fingers=3, mimic_distal=-0.8)), ("A", "C")),
    }


@pytest.fixture(scope="module")
def hands() -> dict[str, tuple[go.Hand, tuple[str, str]]]:
    return _hands()


def _configurations(hand: go.Hand, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    q = rng.uniform(hand.lower, hand.upper, (n, hand.nq))
    q[0], q[1] = hand.lower, hand.upper
    q[2] = np.clip(0.0, hand.lower, hand.upper)  # straight
    at = rng.random((n, hand.nq)) < 0.2  # a fifth of the joints at a limit
    return np.where(at, np.where(rng.random(at.shape) < 0.5, hand.lower, hand.upper), q)


def _prepared(hand: go.Hand, fingers: tuple[str, str], material: str) -> pair_fk.Prepared:
    return pair_fk.build(hand, fingers, go.resolve_contact(material))


def _run(p: pair_fk.Prepared, Q: np.ndarray, full: bool, threads: int | None, shortest: float = pair_fk._SHORTEST):  # noqa: ANN202
    return lines.evaluate_fk(p.tape, Q, p.lam_f, p.r, shortest, _NEG_TINY, full, threads)


def _bits(a: np.ndarray) -> np.ndarray:
    return a.view(np.int64) if a.dtype == np.float64 else a


@pytest.mark.parametrize("full", [False, True])
def test_threaded_chunks_are_one_chunk_bit_for_bit(hands, full: bool) -> None:
    assert len(lines.chunks(N)) == 4 and all(s % lines.CHUNK == 0 for s, _ in lines.chunks(N))
    for name, (hand, fingers) in hands.items():
        p = _prepared(hand, fingers, "ecoflex-00-30")
        Q = _configurations(hand, N, seed=len(name))
        one = _run(p, Q, full, threads=1)
        many = _run(p, Q, full, threads=max(2, workers.WORKERS))
        assert len(one) == len(many) == (9 if full else 3)
        for a, b in zip(one, many, strict=True):
            assert a.shape == b.shape and a.dtype == b.dtype and np.array_equal(_bits(a), _bits(b)), name
        assert 0 < np.count_nonzero(one[1]) < N, name  # both verdicts


def test_the_short_line_named_is_the_first_blocks_on_threads_too(hands) -> None:
    hand, fingers = hands["prototype"]
    p = _prepared(hand, fingers, "dragon-skin-30")
    Q = _configurations(hand, N, seed=4)
    mg = _run(p, Q, False, threads=1)[0]
    # a bound between the lines' lengths: short lines in many grasps of every chunk
    frames = contact_frames(hand, Q)
    length2 = np.sum((frames["A"].point - frames["B"].point) ** 2, axis=1)
    bound = float(np.quantile(length2, 0.3))
    want = _run(p, Q, False, threads=1, shortest=bound)
    assert len(want) == 2 and want[1] < lines.CHUNK  # (line, grasp) in the first chunk
    for threads in (2, 3):
        assert _run(p, Q, False, threads=threads, shortest=bound) == want
    # the first short line only in the last chunk: that one is named
    last = Q.copy()
    far = np.argsort(length2)[::-1][: N - 3 * lines.CHUNK]
    last[: 3 * lines.CHUNK] = Q[far[0]]  # long lines everywhere but the last chunk
    bound = float(np.sort(length2)[len(length2) // 2])
    got = [_run(p, last, False, threads=t, shortest=bound) for t in (1, 2)]
    assert got[0] == got[1] and len(got[0]) == 2 and got[0][1] >= 3 * lines.CHUNK
    assert mg.shape == (N,)


def test_the_lean_pass_is_the_full_16_lines_on_the_same_frames(hands) -> None:
    """One division a line (no flags) against two and the flags, and against CPython floats."""
    for name, (hand, fingers) in hands.items():
        c = go.resolve_contact("dragon-skin-30")
        p = _prepared(hand, fingers, c.material.name)
        Q = _configurations(hand, 3000, seed=7 + len(name))
        mg, hd, bl = _run(p, Q, False, threads=None)
        f = contact_frames(hand, Q, fingers)
        vectors = [
            np.ascontiguousarray(v.T)
            for fr in (f[fingers[0]], f[fingers[1]])
            for v in (fr.point, fr.tangent1, fr.tangent2, fr.normal)
        ]
        lam, r = np.array([p.lam_f]), np.array([p.r])
        full = lines.evaluate(vectors[:4], vectors[4:], lam, r, len(Q), pair_fk._SHORTEST, _NEG_TINY)
        assert np.array_equal(_bits(mg), _bits(full[5])) and np.array_equal(hd, full[6]), name
        assert np.array_equal(bl, full[7]), name
        rows = slice(0, 40)  # the reference run by CPython on the same frames
        out = lines._outputs(40, 40)
        pa, pb, flags, m2, h2, b2 = out
        got = lines._batch_in_python(
            *(v[:, rows] for v in vectors), lam, r, pair_fk._SHORTEST, _NEG_TINY, pa, pb, *flags, m2, h2, b2
        )
        assert got == (-1, -1)
        assert (
            np.array_equal(_bits(mg[rows]), _bits(m2)) and np.array_equal(hd[rows], h2) and np.array_equal(bl[rows], b2)
        )
        ck = math.cos(p.lam_f)  # the lean pass itself in CPython floats (one division a line, no flags)
        k2 = ck * ck
        for g in range(10):
            va, vb = ([v[:, g].tolist() for v in vectors[s : s + 4]] for s in (0, 4))
            scratch = [0.0] * 12, [0.0] * 12, [False] * 16
            lean = lines.lines_at(
                *va, *vb, p.lam_f, k2, p.r, pair_fk._SHORTEST, _NEG_TINY, *scratch, *scratch[2:], [], False
            )
            assert lean[1:] == (mg[g], hd[g], bl[g]) and scratch[2] == [False] * 16
        assert 0 < np.count_nonzero(hd) < len(Q), name


def test_a_single_call_is_its_row_of_a_threaded_batch(hands) -> None:
    hand, fingers = hands["allegro-right"]
    Q = _configurations(hand, N, seed=11)
    batch = go.equilibrium(hand, Q, "ecoflex-00-50", fingers=fingers)
    rows = list(range(0, N, 97)) + [N - 1]
    for k in rows:
        one = go.equilibrium(hand, Q[k], "ecoflex-00-50", fingers=fingers)
        assert one.holds is bool(batch.holds[k]) and one.margin == float(batch.margin[k])
        assert np.float64(one.margin).view(np.int64) == batch.margin[k : k + 1].view(np.int64)[0]
        assert (
            np.array_equal(one.pair.points_b, batch.pair.points_b[k])
            and int(one.pair.best_line) == batch.pair.best_line[k]
        )


def test_several_threads_run_the_threaded_batch_on_one_hand(hands) -> None:
    hand, fingers = hands["prototype"]
    batches = [_configurations(hand, N, seed=20 + t) for t in range(3)]
    want = [go.equilibrium(hand, Q, "dragon-skin-30", fingers=fingers) for Q in batches]
    want = [(w.margin.copy(), w.holds.copy(), w.pair.holding.copy()) for w in want]
    bad = []

    def work(t: int) -> None:
        for rep in range(2):
            k = (t + rep) % 3
            got = go.equilibrium(hand, batches[k], "dragon-skin-30", fingers=fingers)
            if not (np.array_equal(got.margin, want[k][0]) and np.array_equal(got.holds, want[k][1])):
                bad.append((t, rep, "margin"))
            if not np.array_equal(got.pair.holding, want[k][2]):
                bad.append((t, rep, "holding"))

    run_threads(work, 3)
    assert bad == []


def test_a_kernel_that_lists_grasp_lines_alone_compiles_in_a_fresh_interpreter() -> None:
    """grasp_lines calls lines_at: jit.Kernel registers a helper's own helpers (kernel_helpers)."""
    import subprocess
    import sys

    code = (
        "import numpy as np\nfrom graspopt.contact import lines\nfrom graspopt.model.jit import Kernel\n"
        "def k(x):\n    p, f = np.empty(12), np.empty(16, dtype=np.bool_)\n"
        "    return lines.grasp_lines((x, 0., 0.), (0., 1., 0.), (0., 0., 1.), (1., 0., 0.), (-x, 0., 0.),"
        " (0., 1., 0.), (0., 0., 1.), (-1., 0., 0.), 0.5, 1e-3, 1e-18, -5e-324, p, p.copy(), f, f, f)\n"
        "def sig():\n    from numba import types as t\n"
        "    return t.Tuple((t.int64, t.float64, t.boolean, t.int64))(t.float64)\n"
        "print(Kernel(k, sig, (lines.grasp_lines,))(0.03) == k(0.03))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False, timeout=300)
    assert done.returncode == 0 and done.stdout.strip() == "True", done.stderr[-2000:]


def test_contact_frames_of_a_threaded_batch_are_its_rows_one_chunk_at_a_time(hands) -> None:
    """kinematics.frames runs batches of more than workers.CHUNK on the threads: the same bits."""
    from graspopt.model import kinematics

    for name, (hand, fingers) in hands.items():
        Q = _configurations(hand, N, seed=30 + len(name))
        tape = hand_tape(hand, fingers)
        whole = kinematics.frames(tape, Q)
        parts = [kinematics.frames(tape, Q[s:e]) for s, e in workers.spans(N, 1000)]  # each on one thread
        assert np.array_equal(_bits(whole), _bits(np.concatenate(parts, axis=-1))), name
        assert len(workers.spans(N, workers.CHUNK)) > 1
