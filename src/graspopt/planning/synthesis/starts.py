"""Seeded starts for the synthesis NLP: sampled finger poses that nearly pinch the object.

Each finger's joints are sampled uniformly inside their limits (narrowed by the limit margin),
the other joints at the rest configuration; the contact frames of every sample come from one
batched forward kinematics (:func:`graspopt.contact.fingertips.contact_frames`). Every
combination of a sample of finger A with a sample of finger B (``samples²`` pairs) is scored
by how nearly it pinches the object::

    score = ((|c_B − c_A| − D) / D)²  +  (1 − n_A·u)  +  (1 + n_B·u),      u = unit(c_B − c_A)

D the sphere's diameter or the cube's edge: 0 for contacts a diameter apart whose pad normals
both lie along the line between them. The best combinations — each sample used at most once —
are the starts; the object's centre starts midway between the contacts, and a cube's face normal along the
line between them. The samples also bound what the pair can hold:
the distances between contacts whose pads face each other within 45°
(:attr:`PairStarts.opposed_distances`), which the error for an impossible object quotes.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from ...contact.fingertips import contact_frames
from ...model.hand import Hand

__all__ = ["PairStarts", "pair_starts"]

#: Pads "face each other" for the workspace bounds of the error message when both normals lie
#: within this angle of the line between the contacts [rad].
OPPOSED = math.radians(45.0)


@dataclass(frozen=True)
class PairStarts:
    """The starts of one finger pair.

    Attributes:
        z0: Per start, the finger joints, the object's centre and (cube) finger A's face
            normal, ``(nx + 3,)`` or ``(nx + 6,)`` [rad, m, -].
        scores: Per start, its score (module docstring), best first.
        opposed_distances: (min, max) contact distance over the sampled combinations whose
            pads face each other within :data:`OPPOSED` [m], or None if none does.
        max_distance: The largest distance between the two contacts over every sampled
            combination [m].
    """

    z0: tuple[np.ndarray, ...]
    scores: tuple[float, ...]
    opposed_distances: tuple[float, float] | None
    max_distance: float


def _samples(hand: Hand, finger: str, q_rest: np.ndarray, limit_margin: float, n: int, rng: np.random.Generator):
    f = hand.finger(finger)
    idx = list(f.q_indices)
    lo, hi = hand.lower[idx], hand.upper[idx]
    delta = limit_margin * (hi - lo)
    x = rng.uniform(lo + delta, hi - delta, (n, len(idx)))
    q = np.tile(q_rest, (n, 1))
    q[:, idx] = x
    frame = contact_frames(hand, q, (f.name,))[f.name]
    return x, np.asarray(frame.point), np.asarray(frame.normal)


def _best_first(score: np.ndarray, k: int) -> Iterator[int]:
    """The flat indices of ``score`` in the order of a stable ascending sort, lazily.

    The best ``k`` are sorted first (``argpartition``, every index tied with the k-th included,
    then a stable sort of those, which breaks ties by index as the full stable sort does); the rest
    are sorted only if the caller walks past them. The order equals
    ``np.argsort(score, kind="stable")`` (tests/planning/test_synthesis.py) at a fraction of its
    cost: the full sort of a pair's 160 000 combinations takes about 30 ms.
    """
    if k >= score.size:
        yield from np.argsort(score, kind="stable").tolist()
        return
    cut = score[np.argpartition(score, k)[:k]].max()
    head = np.flatnonzero(score <= cut)  # in index order
    yield from head[np.argsort(score[head], kind="stable")].tolist()
    rest = np.flatnonzero(score > cut)
    yield from rest[np.argsort(score[rest], kind="stable")].tolist()


def pair_starts(
    hand: Hand,
    fingers: tuple[str, str],
    kind: str,
    size: float,
    q_rest: np.ndarray,
    limit_margin: float,
    samples: int,
    n_starts: int,
    rng: np.random.Generator,
) -> PairStarts:
    """The ``n_starts`` best sampled combinations of two fingers for an object of ``size`` [m].

    Args:
        hand: The hand.
        fingers: The pair (A, B).
        kind: ``"sphere"`` or ``"cube"``.
        size: The sphere's diameter or the cube's edge [m].
        q_rest: The configuration of every joint that is not sampled [rad].
        limit_margin: Fraction of each joint's range kept from its limits.
        samples: Samples per finger.
        n_starts: Starts to return.
        rng: The random generator (seeded by the caller).
    """
    xa, ca_, na = _samples(hand, fingers[0], q_rest, limit_margin, samples, rng)
    xb, cb, nb = _samples(hand, fingers[1], q_rest, limit_margin, samples, rng)
    w = cb[None, :, :] - ca_[:, None, :]  # (i, j, 3)
    dist = np.linalg.norm(w, axis=-1)
    u = w / np.maximum(dist, 1e-12)[..., None]
    cos_a = np.einsum("ijk,ik->ij", u, na)
    cos_b = -np.einsum("ijk,jk->ij", u, nb)
    score = ((dist - size) / size) ** 2 + (1.0 - cos_a) + (1.0 - cos_b)
    opposed = (cos_a >= math.cos(OPPOSED)) & (cos_b >= math.cos(OPPOSED))
    bounds = (float(dist[opposed].min()), float(dist[opposed].max())) if opposed.any() else None
    order = _best_first(score.reshape(-1), n_starts * samples)
    used_a: set[int] = set()
    used_b: set[int] = set()
    z0, scores = [], []
    for flat in order:
        i, j = divmod(int(flat), samples)
        if i in used_a or j in used_b:
            continue
        used_a.add(i)
        used_b.add(j)
        m0 = 0.5 * (ca_[i] + cb[j])
        face = [-u[i, j]] if kind == "cube" else []  # A's face looks back along the line
        z0.append(np.concatenate([xa[i], xb[j], m0, *face]))
        scores.append(float(score[i, j]))
        if len(z0) == n_starts:
            break
    return PairStarts(tuple(z0), tuple(scores), bounds, float(dist.max()))
