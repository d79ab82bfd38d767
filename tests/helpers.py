"""Independent-path helpers shared by several test files (numpy and Pinocchio only, no graspopt).

Imported as ``from helpers import ...``: pytest's default ``prepend`` import mode puts ``tests/``
on ``sys.path`` (there is no ``tests/__init__.py``).
"""

from __future__ import annotations

import importlib.metadata
import math
import sys
import threading
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pinocchio as pin

REPO = Path(__file__).resolve().parents[1]
#: The prototype URDF as the package ships it.
PROTOTYPE_URDF = REPO / "src" / "graspopt" / "model" / "urdf" / "two_finger_hand.urdf"
#: The built-in materials, hardest first (materials.py).
MATERIALS = ("dragon-skin-30", "ecoflex-00-50", "ecoflex-00-30")


def allegro_urdf(side: str = "right") -> Path:
    """The Allegro ``side`` ("right" or "left") hand from example-robot-data (data only, no Python module)."""
    dist = importlib.metadata.distribution("example-robot-data")
    rel = f"share/example-robot-data/robots/allegro_hand_description/urdf/allegro_{side}_hand.urdf"
    for entry in dist.files or ():
        if str(entry).endswith(rel):
            return Path(str(dist.locate_file(entry)))
    raise FileNotFoundError(f"example-robot-data ships no {rel}")


def random_configurations(model: pin.Model, n: int, seed: int) -> np.ndarray:
    """n configurations (n, nq), uniform within the joint limits; continuous joints get a
    uniform angle written as (cos, sin)."""
    rng = np.random.default_rng(seed)
    lo, hi = model.lowerPositionLimit.copy(), model.upperPositionLimit.copy()
    q = np.empty((n, model.nq))
    for j in range(1, model.njoints):
        jm = model.joints[j]
        i = jm.idx_q
        if jm.nq == 1:
            q[:, i] = rng.uniform(lo[i], hi[i], n)
        elif jm.shortname().startswith(("JointModelRUB", "JointModelRevoluteUnbounded")):
            angle = rng.uniform(-np.pi, np.pi, n)
            q[:, i], q[:, i + 1] = np.cos(angle), np.sin(angle)
        else:  # pragma: no cover - the test models hold no other joint types
            raise AssertionError(jm.shortname())
    return q


def rodrigues(w: np.ndarray) -> np.ndarray:
    """R = I + sin θ K + (1 − cos θ) K², K the cross matrix of the unit axis (no library)."""
    theta = float(np.linalg.norm(w))
    if theta == 0.0:
        return np.eye(3)
    k = w / theta
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(theta) * K + (1.0 - math.cos(theta)) * K @ K


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A uniformly random proper rotation (QR of a Gaussian matrix, signs fixed, det +1)."""
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q


def fk(hand, finger: str, q: np.ndarray):
    """(contact c, distal direction d, flexion axis a of the last joint), world frame, from Pinocchio."""
    model = hand.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    f = hand.finger(finger)
    c = data.oMf[model.getFrameId(f.contact_frame)].translation.copy()
    last = model.getJointId(f.joint_names[-1])
    assert model.joints[last].shortname() == "JointModelRY"  # the prototype's flexion joints turn about their y
    a = data.oMi[last].rotation[:, 1].copy()
    d = c - data.oMi[last].translation
    return c, d / np.linalg.norm(d), a


def beta_by_fk(hand, finger: str, q: np.ndarray, com: np.ndarray) -> float:
    """β: signed angle from the distal link d to u = m − c, turning about −a (a: flexion axis).

    In the in-plane angle sense (from the finger's front e_x towards its yaw axis e_z), a
    positive turn about the flexion axis lowers the angle, so the sense is about −a.
    """
    c, d, a = fk(hand, finger, q)
    u = com - c
    u = u - (u @ a) * a
    return math.atan2(float(np.cross(d, u) @ -a), float(d @ u))


def run_threads(work: Callable[[int], None], n: int) -> None:
    """Run ``work(0) … work(n - 1)`` in ``n`` threads at a 1 µs switch interval (restored after)."""
    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    try:
        threads = [threading.Thread(target=work, args=(t,)) for t in range(n)]
        for th in threads:
            th.start()
        for th in threads:
            th.join()
    finally:
        sys.setswitchinterval(old)


def plan_starts(hand, grasp, rng: np.random.Generator, near: int = 6, anywhere: int = 0) -> list[np.ndarray]:  # noqa: ANN001
    """Configurations to start a plan step from: the grasp's q, each of its fingers' joints at each limit,
    straight fingers (L2, L3, L4 in line), ``near`` random ones within 0.3 rad of the grasp's and
    ``anywhere`` uniform within the limits (other branches, θ1 turned away from the target)."""
    out = [grasp.q.copy()]
    for f in grasp.fingers:
        for j in hand.finger(f).q_indices:
            for bound in (hand.lower[j], hand.upper[j]):
                q = grasp.q.copy()
                q[j] = bound
                out.append(q)
    straight = grasp.q.copy()
    for f in grasp.fingers:
        straight[list(hand.finger(f).q_indices[1:])] = 0.0
    out.append(straight)
    out.extend(np.clip(grasp.q + rng.uniform(-0.3, 0.3, (near, hand.nq)), hand.lower, hand.upper))
    if anywhere:
        out.extend(rng.uniform(hand.lower, hand.upper, (anywhere, hand.nq)))
    return out
