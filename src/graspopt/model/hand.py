"""The hand model: a URDF loaded by Pinocchio, its fingers and their contact frames.

Frames: the world frame W is the root frame of the URDF (the palm). ``q`` is always the whole
hand's configuration in Pinocchio's order (``hand.joint_names``); finger-level values are
``q[finger.q_indices]`` in ``finger.joint_names`` order.

Fingers are found from the kinematic tree: each leaf link (a link with no child) carried by at
least one actuated joint is a fingertip, its frame is the finger's contact frame, and the
finger's joints are the joints that support it and no other fingertip. Third-party hands can
name their tip links explicitly; the Allegro hands from example-robot-data come with names.

A URDF is loaded as it is written (:func:`load_hand`): checked and bounded in size first
(:mod:`graspopt.model.urdf_checks`), ``<mimic>`` joints following their leader (``q`` holds the
independent joints only), joints named in ``lock`` fixed (:mod:`graspopt.model.locking`), tips
given as a link plus an offset, and the fingertip radius read from the tip's collision
geometry (:mod:`graspopt.model.tips`).
"""

from __future__ import annotations

import math
import os
import threading
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from importlib import metadata
from pathlib import Path

import numpy as np
import pinocchio as pin

from .. import checks
from ..errors import FrameNotFound, HandModelError, InvalidInput, UnsupportedFingerStructure
from .generator import PROTOTYPE, PROTOTYPE_URDF, HandParameters, hand_urdf
from .locking import LockSpec, lock_values, narrow_mimic_limits, reduce_model
from .mjcf import build_mjcf_model, is_mjcf
from .structure import PaperFinger, analyse_paper_finger, joint_axis
from .tips import DEFAULT_TIP_RADIUS, TipSpec, frame_by_name, resolve_tips, sphere_at_contact, tip_radius
from .urdf_checks import UrdfFacts, check_urdf_size, read_urdf
from .urdf_rules import pinocchio_urdf

__all__ = ["BUILTIN_HANDS", "Finger", "Hand", "load_hand"]

#: Built-in hands: name -> (URDF relative to example-robot-data's share folder, tip link per finger).
_ALLEGRO_TIPS = {"index": "link_3.0_tip", "middle": "link_7.0_tip", "ring": "link_11.0_tip", "thumb": "link_15.0_tip"}
BUILTIN_HANDS: Mapping[str, tuple[str, Mapping[str, str] | None]] = {
    "prototype": ("", None),
    "allegro-right": ("robots/allegro_hand_description/urdf/allegro_right_hand.urdf", _ALLEGRO_TIPS),
    "allegro-left": ("robots/allegro_hand_description/urdf/allegro_left_hand.urdf", _ALLEGRO_TIPS),
}


def _example_robot_data_file(relative: str) -> Path:
    """Locate a file of the installed example-robot-data distribution (no hard-coded prefix)."""
    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError as exc:  # pragma: no cover - a core dependency
        raise HandModelError("example-robot-data is not installed: pip install example-robot-data") from exc
    for entry in dist.files or ():
        if str(entry).replace("\\", "/").endswith("share/example-robot-data/" + relative):
            return Path(str(dist.locate_file(entry))).resolve()
    raise HandModelError(f"example-robot-data {dist.version} does not ship {relative!r}")


@dataclass(frozen=True)
class Finger:
    """One finger of a hand.

    Attributes:
        name: Finger name (``A``, ``B`` on the prototype; ``index`` … on Allegro).
        joint_names: The finger's joints from the palm outwards.
        joint_ids: Their Pinocchio joint ids.
        q_indices: Their indices into the hand configuration ``q``.
        contact_frame: Name of the contact frame (the clearance-sphere centre).
        contact_frame_id: Its Pinocchio frame id.
        tip_radius: Fingertip radius R [m] (for the Hertz clearance radius): the tip link's
            collision sphere, capsule or cylinder, else :data:`~graspopt.model.tips.DEFAULT_TIP_RADIUS`.
        tip_radius_source: Where ``tip_radius`` comes from, in words.
        mimic_joint_names: The finger's mimic joints (no coordinate of their own), palm outwards.
        distal_joint_id: The joint that carries the contact frame (the last moving joint,
            mimic or not); ``-1`` means ``joint_ids[-1]``.
        closing_sign: +1 if the finger closes (flexes towards its pad) by turning positively
            about the distal joint's axis as written, −1 if negatively (a mirrored URDF).
        tip_sphere: Whether the tip is a collision sphere of radius ``tip_radius`` centred on
            the contact frame (:func:`~graspopt.model.tips.sphere_at_contact`).
        contact_normal: None (the pad normal ``s a × d``, :meth:`Hand.pad_normal`), or a
            contact placed on the tip sphere (:mod:`graspopt.model.placed`): its unit normal,
            fixed in the distal joint's frame; the distal direction is then taken perpendicular
            to it.
    """

    name: str
    joint_names: tuple[str, ...]
    joint_ids: tuple[int, ...]
    q_indices: tuple[int, ...]
    contact_frame: str
    contact_frame_id: int
    tip_radius: float = DEFAULT_TIP_RADIUS
    tip_radius_source: str = "default"
    mimic_joint_names: tuple[str, ...] = ()
    distal_joint_id: int = -1
    closing_sign: int = 1
    tip_sphere: bool = False
    contact_normal: tuple[float, float, float] | None = None

    @property
    def distal_joint(self) -> int:
        """Pinocchio id of the joint that carries the contact frame."""
        return self.joint_ids[-1] if self.distal_joint_id < 0 else self.distal_joint_id


class Hand:
    """A robot hand on Pinocchio, with its fingers.

    Build it with :func:`load_hand`. The hand is immutable; methods that take ``q`` run
    forward kinematics on a ``pinocchio.Data`` of the calling thread (:meth:`data`), so every
    method is safe to call from several threads on one hand.

    Attributes:
        model: The Pinocchio model.
        urdf: Absolute path of the URDF, or ``None`` for a hand built from a string.
        fingers: The fingers, in the order of their contact frames in the model.
        params: The :class:`~graspopt.model.generator.HandParameters` the hand was generated
            from (the prototype, or ``load_hand(HandParameters(...))``), else ``None``.
    """

    def __init__(
        self,
        model: pin.Model,
        fingers: Sequence[Finger],
        urdf: Path | None = None,
        locked: Mapping[str, float] | None = None,
        params: HandParameters | None = None,
    ) -> None:
        self.model = model
        self.urdf = urdf
        #: Joints fixed at load (``lock``), name -> value [rad or m]; they are not in ``q``.
        self.locked: dict[str, float] = dict(locked or {})
        self.params = params
        self.fingers: tuple[Finger, ...] = tuple(fingers)
        self._local = threading.local()  # one pinocchio.Data per thread: see data()
        self._by_name = {f.name: f for f in self.fingers}

    # ------------------------------------------------------------------ structure
    @property
    def nq(self) -> int:
        """Size of the configuration vector."""
        return int(self.model.nq)

    @cached_property
    def joint_names(self) -> tuple[str, ...]:
        """Joint names in the order of ``q`` (one entry per configuration coordinate)."""
        names = [""] * self.nq
        for j in range(1, self.model.njoints):
            joint = self.model.joints[j]
            for k in range(joint.nq):
                names[joint.idx_q + k] = self.model.names[j] if joint.nq == 1 else f"{self.model.names[j]}[{k}]"
        return tuple(names)

    @property
    def lower(self) -> np.ndarray:
        """Lower joint limits, in the order of ``q`` [rad].

        A leader of mimic joints has its URDF range narrowed to where its followers stay
        inside theirs (:mod:`graspopt.model.locking`).
        """
        return np.array(self.model.lowerPositionLimit)

    @property
    def upper(self) -> np.ndarray:
        """Upper joint limits, in the order of ``q`` [rad]."""
        return np.array(self.model.upperPositionLimit)

    def neutral(self) -> np.ndarray:
        """The configuration in the middle of every joint's limits [rad]."""
        return 0.5 * (self.lower + self.upper)

    def finger(self, finger: str | Finger) -> Finger:
        """The finger of that name (a :class:`Finger` of this hand passes through).

        Raises:
            FrameNotFound: a name the hand has no finger of.
            InvalidInput: neither a name nor a :class:`Finger`, or a Finger of another hand.
        """
        if isinstance(finger, Finger):
            own = self._by_name.get(finger.name)
            if own != finger:
                raise InvalidInput(
                    f"finger: expected a Finger of this hand ({', '.join(self._by_name)}), got one of another hand: "
                    f"{finger.name!r} on frame {finger.contact_frame!r} (pass its name to use this hand's)"
                )
            return own  # type: ignore[return-value]
        if not isinstance(finger, str):
            raise InvalidInput(f"finger: expected a finger name (str) or a Finger, got {checks.describe(finger)}")
        try:
            return self._by_name[finger]
        except KeyError:
            raise FrameNotFound("finger", finger, self._by_name) from None

    def paper_finger(self, finger: str | Finger) -> PaperFinger:
        """The paper-structure geometry of a finger.

        Raises:
            UnsupportedFingerStructure: the finger does not have the paper's structure; the
                message names the joint that breaks it.
        """
        f = self.finger(finger)
        cached = self._paper.get(f.name)
        if isinstance(cached, UnsupportedFingerStructure):
            raise cached
        return cached  # type: ignore[return-value]

    @cached_property
    def _paper(self) -> dict[str, PaperFinger | UnsupportedFingerStructure]:
        out: dict[str, PaperFinger | UnsupportedFingerStructure] = {}
        for f in self.fingers:
            if f.contact_normal is not None:
                out[f.name] = UnsupportedFingerStructure(
                    f.name,
                    self.model.names[f.distal_joint],
                    "carries a contact placed on its tip sphere (graspopt.model.placed)",
                )
                continue
            try:
                out[f.name] = analyse_paper_finger(self.model, f.name, f.joint_ids, f.contact_frame_id, f.closing_sign)
            except UnsupportedFingerStructure as exc:
                out[f.name] = exc
        return out

    def is_paper_structured(self, finger: str | Finger) -> bool:
        """Whether the closed form can solve this finger."""
        return not isinstance(self._paper[self.finger(finger).name], UnsupportedFingerStructure)

    # ------------------------------------------------------------------ inputs
    def check_q(self, q: object, *, batch: bool = False) -> np.ndarray:
        """Validate a configuration: shape ``(nq,)`` (or ``(N, nq)`` when ``batch``), finite.

        Returns:
            The configuration as a float array.

        Raises:
            InvalidInput: wrong shape or a non-finite value.
        """
        arr = checks.array("q", q, f"{self.nq} joint values [rad]")
        ok = arr.shape == (self.nq,) or (batch and arr.ndim == 2 and arr.shape[1] == self.nq)
        if not ok:
            want = f"({self.nq},)" + (f" or (N, {self.nq})" if batch else "")
            raise InvalidInput(f"q: expected shape {want} (joints {', '.join(self.joint_names)}), got {arr.shape}")
        if not np.isfinite(arr).all():
            bad = np.argwhere(~np.isfinite(arr))[0]
            raise InvalidInput(
                f"q: expected finite values, got {arr[tuple(bad)]} at index {tuple(int(i) for i in bad)}"
            )
        return arr

    def within_limits(self, q: object, tol: float = 1e-12) -> np.ndarray:
        """Per joint, whether ``q`` lies within the limits (``tol`` [rad] of slack)."""
        arr = self.check_q(q, batch=True)
        return (arr >= self.lower - tol) & (arr <= self.upper + tol)

    # ------------------------------------------------------------------ kinematics
    def data(self) -> pin.Data:
        """The calling thread's ``pinocchio.Data`` of this hand, made on its first use.

        Pinocchio writes every forward-kinematics result into a ``Data``, so threads sharing
        one would read each other's placements. A ``Data`` per thread (``threading.local``)
        was measured cheapest on the prototype: framesForwardKinematics 758 ns on one shared
        Data, 826 ns through threading.local, 1039 ns under a lock (uncontended), 22 µs with
        a new Data per call (``createData`` alone is 22 µs; 38 µs for the Allegro hand).
        Whatever reads a result must read it in the thread that computed it, before that
        thread's next forward-kinematics call on this hand.
        """
        try:
            return self._local.data
        except AttributeError:
            data = self._local.data = self.model.createData()
            return data

    def _fk(self, q: np.ndarray) -> pin.Data:
        data = self.data()
        pin.framesForwardKinematics(self.model, data, q)
        return data

    def frame_placement(self, frame: str, q: object) -> pin.SE3:
        """Placement of a frame in the world frame at ``q`` (a copy)."""
        checks.instance("frame", frame, str, "a frame name (str)")
        fid = frame_by_name(self.model, frame)
        data = self._fk(self.check_q(q))
        return pin.SE3(data.oMf[fid])

    def contact_points(self, q: object) -> dict[str, np.ndarray]:
        """Contact points (clearance-sphere centres) of every finger in the world frame [m].

        Args:
            q: Hand configuration ``(nq,)`` or a batch ``(N, nq)`` [rad].

        Returns:
            Finger name -> point ``(3,)`` (or ``(N, 3)`` for a batch).
        """
        arr = self.check_q(q, batch=True)
        rows = np.atleast_2d(arr)
        out = {f.name: np.empty((len(rows), 3)) for f in self.fingers}
        for i, qi in enumerate(rows):
            data = self._fk(qi)
            for f in self.fingers:
                out[f.name][i] = data.oMf[f.contact_frame_id].translation
        return {k: (v[0] if arr.ndim == 1 else v) for k, v in out.items()}

    def contact_jacobian(self, finger: str | Finger, q: object) -> np.ndarray:
        """Translational Jacobian of a finger's contact point, world-aligned, (3, nv) [m/rad]."""
        f = self.finger(finger)
        qq = self.check_q(q)
        J = pin.computeFrameJacobian(self.model, self.data(), qq, f.contact_frame_id, pin.LOCAL_WORLD_ALIGNED)
        return np.array(J[:3])

    def finger_axes(self, finger: str | Finger, q: object) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The finger plane's axes ``(e_x, e_y, e_z)`` in the world frame at ``q``.

        ``e_z`` is the yaw axis, ``e_y`` the flexion axis, ``e_x`` the front of the finger
        (see :mod:`graspopt.model.structure`). Paper-structured fingers only.
        """
        pf = self.paper_finger(finger)
        f = self.finger(finger)
        data = self._fk(self.check_q(q))
        R = data.oMi[f.joint_ids[0]].rotation
        return R @ pf.e_x, R @ pf.e_y, R @ pf.e_z

    def distal_direction(self, finger: str | Finger, q: object) -> np.ndarray:
        """Unit direction of the distal link (last joint -> contact point), world frame."""
        f = self.finger(finger)
        return self._distal(self._fk(self.check_q(q)), f)

    def _distal(self, data: pin.Data, f: Finger) -> np.ndarray:
        d = data.oMf[f.contact_frame_id].translation - data.oMi[f.distal_joint].translation
        if f.contact_normal is not None:  # a placed contact: d perpendicular to its own normal
            n = data.oMi[f.distal_joint].rotation @ np.asarray(f.contact_normal)
            d = d - (d @ n) * n
        n = math.sqrt(d.dot(d))  # what np.linalg.norm computes for a vector, without its overhead
        if n < 1e-9:
            raise UnsupportedFingerStructure(
                f.name, self.model.names[f.distal_joint], "coincides with the contact frame (zero-length distal link)"
            )
        return d / n

    def distal_angle(self, finger: str | Finger, q: object) -> float:
        """ω: the angle of L4 in the finger plane [rad], eqs. (1)–(3).

        Measured from the finger's front axis ``e_x`` towards its yaw axis ``e_z``, both taken at
        the configuration's θ1. Paper-structured fingers only.
        """
        e_x, _, e_z = self.finger_axes(finger, q)
        d = self.distal_direction(finger, q)
        return math.atan2(float(d @ e_z), float(d @ e_x))

    def pad_normal(self, finger: str | Finger, q: object) -> np.ndarray:
        """Unit pad normal of the fingertip in the world frame.

        Perpendicular to the distal link, in the plane the last joint moves it in, on the side
        the finger closes towards: ``n = s a × d`` with ``a`` the axis of the joint carrying the
        contact frame, ``d`` the distal direction and ``s`` the finger's ``closing_sign`` (read
        from its flexion joints' limits, so a mirrored URDF gives the same pad). On a
        paper-structured finger with ``s = +1`` this is ``sin ω e_x − cos ω e_z``, the
        finger's front, which faces the grasped object.
        """
        f = self.finger(finger)
        data = self._fk(self.check_q(q))
        return self._normal(data, f, self._distal(data, f))

    def _normal(self, data: pin.Data, f: Finger, d: np.ndarray) -> np.ndarray:
        j = f.distal_joint
        if f.contact_normal is not None:  # a contact placed on the tip sphere (graspopt.model.placed)
            return data.oMi[j].rotation @ np.asarray(f.contact_normal)
        a0, a1, a2 = (f.closing_sign * (data.oMi[j].rotation @ self._last_axes[j])).tolist()
        d0, d1, d2 = d.tolist()
        # a × d as np.cross computes it (each component one product minus another), without its overhead
        n = np.array([a1 * d2 - a2 * d1, a2 * d0 - a0 * d2, a0 * d1 - a1 * d0])
        return n / math.sqrt(n.dot(n))

    @cached_property
    def _last_axes(self) -> dict[int, np.ndarray]:
        """Each finger's last joint axis in its own frame (:func:`~graspopt.model.structure.joint_axis`)."""
        return {f.distal_joint: joint_axis(self.model, f.distal_joint) for f in self.fingers}

    def tip_geometry(
        self, q: object, fingers: Sequence[str | Finger] | None = None
    ) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """Per finger, ``(c, d, n)`` at ``q`` from one forward-kinematics pass, world frame.

        ``c`` the contact point [m], ``d`` the distal direction and ``n`` the pad normal: the
        numbers :meth:`contact_points`, :meth:`distal_direction` and :meth:`pad_normal` give
        (each of which runs a pass of its own), for a single configuration ``(nq,)``.
        """
        data = self._fk(self.check_q(q))
        out = {}
        for name in fingers if fingers is not None else self.fingers:
            f = self.finger(name)
            d = self._distal(data, f)
            out[f.name] = (np.array(data.oMf[f.contact_frame_id].translation), d, self._normal(data, f, d))
        return out

    def __repr__(self) -> str:
        src = self.urdf.name if self.urdf else "<string>"
        return f"Hand({src!r}, fingers={[f.name for f in self.fingers]}, nq={self.nq})"


#: Largest angle between two joint axes still counted as one flexion direction when the
#: closing side is read from the limits [rad] (3 deg: a finger's flexion axes are parallel up
#: to the URDF's rounding; its yaw and abduction axes stand at tens of degrees).
_FLEXION_ANGLE = math.radians(3.0)


def _closing_sign(model: pin.Model, joints: Sequence[int], distal: int) -> int:
    """+1 if the finger flexes by positive turns about the distal joint's axis, −1 if negative.

    Sums, over the finger's revolute joints parallel to the distal joint's axis, the middle
    of each joint's range times the sign of its axis along the distal one: a finger's range
    reaches further towards closing than opening. Ranges symmetric about 0 say nothing, and
    give +1 (the URDF's own sign).
    """
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    if model.joints[distal].shortname().startswith("JointModelP"):
        return 1
    try:
        a_last = data.oMi[distal].rotation @ joint_axis(model, distal)
    except HandModelError:
        return 1
    total = 0.0
    for j in joints:
        jm = model.joints[j]
        short = jm.shortname()
        if short.startswith("JointModelP") or short.startswith("JointModelRUB"):
            continue
        try:
            cos = float(a_last @ (data.oMi[j].rotation @ joint_axis(model, j)))
        except HandModelError:
            continue
        if abs(cos) < math.cos(_FLEXION_ANGLE):
            continue
        i = jm.idx_q
        mid = 0.5 * float(model.lowerPositionLimit[i] + model.upperPositionLimit[i])
        if short == "JointModelMimic":
            ext = jm.extract()
            mid = float(ext.scaling) * mid + float(ext.offset)
        total += mid if cos > 0 else -mid
    return -1 if total < -1e-12 else 1


def _leaf_tips(model: pin.Model, facts: UrdfFacts | None) -> dict[str, int]:
    """Finger name -> frame id of each leaf link (no child joint in the URDF) carried by a joint."""
    frames = model.frames
    if facts is None:
        has_child = {fr.parentFrame for fr in frames}
        leaves = [fr.name for i, fr in enumerate(frames) if fr.type == pin.FrameType.BODY and i not in has_child]
    else:
        leaves = list(facts.leaf_links)
    ids = [frame_by_name(model, name, "link") for name in leaves if model.existFrame(name)]
    leaf = [i for i in ids if frames[i].parentJoint != 0]
    # A generated hand's tips are "<finger>_contact"; other leaf links keep their name.
    return {frames[i].name.removesuffix("_contact") or frames[i].name: i for i in leaf}


def _discover_fingers(
    model: pin.Model,
    tips: Mapping[str, TipSpec] | Sequence[TipSpec] | None,
    facts: UrdfFacts | None = None,
) -> list[Finger]:
    frames = model.frames
    ids = _leaf_tips(model, facts) if tips is None else resolve_tips(model, tips)
    if not ids:
        raise HandModelError(
            "the URDF has no fingertip: no leaf link is carried by a moving joint (are all joints locked?); "
            "name the tips with tips=[...]"
        )
    chains = {k: [j for j in model.supports[frames[i].parentJoint] if j != 0] for k, i in ids.items()}
    if tips is None:  # leaf links hanging on another tip's joints (covers, sensors) are no fingertips
        inner = sorted(k for k in chains if any(o != k and set(chains[k]) <= set(chains[o]) for o in chains))
        if inner:
            outer = [frames[ids[k]].name for k in chains if k not in inner]
            raise HandModelError(
                f"the leaf links {', '.join(repr(frames[ids[k]].name) for k in inner)} hang on the joints of other "
                f"fingertips, so graspopt cannot tell the fingertips from them; name the fingertips: tips={outer!r} "
                f"(CLI: {' '.join(f'--tip {name}={name}' for name in outer)})"
            )
    fingers = []
    for fname, fid in ids.items():
        tip = frames[fid].name
        others = {j: k for k, s in chains.items() if k != fname for j in s}
        own = [j for j in chains[fname] if j not in others]
        multi = [j for j in chains[fname] if model.joints[j].nq > 1 or model.joints[j].nq != model.joints[j].nv]
        if multi:
            j = multi[0]
            raise HandModelError(
                f"finger {fname!r}: joint {model.names[j]!r} under its tip {tip!r} is a {model.joints[j].shortname()} "
                f"of {model.joints[j].nq} coordinates (a floating or moving base); graspopt needs one-coordinate "
                f"joints on a fixed palm: lock it, lock=[{model.names[j]!r}] (fixed at its neutral placement), "
                "or remove it"
            )
        if not own:
            raise HandModelError(
                f"finger {fname!r}: its tip {tip!r} has no joint of its own (it moves only with the joints of "
                f"{', '.join(sorted({others[j] for j in chains[fname]})) or 'no finger'}); name the fingertips "
                "with tips=[...], or lock the shared joints with lock=[...]"
            )
        shared = [model.names[j] for j in chains[fname] if j in others]
        if shared:
            with_ = sorted({others[model.getJointId(n)] for n in shared})
            raise HandModelError(
                f"finger {fname!r} sits on the moving joint(s) {', '.join(map(repr, shared))}, shared with "
                f"{', '.join(map(repr, with_))} (a wrist or an arm); graspopt needs each finger on a fixed palm: "
                f"lock them, lock={{{', '.join(f'{n!r}: 0.0' for n in shared)}}} (CLI: "
                f"{' '.join(f'--lock {n}=0' for n in shared)})"
            )
        distal = int(frames[fid].parentJoint)
        if float(np.linalg.norm(frames[fid].placement.translation)) < 1e-9:
            raise HandModelError(
                f"finger {fname!r}: its tip frame {tip!r} sits on joint {model.names[distal]!r} (0 mm from its "
                f"axis), which gives no fingertip direction; give the contact point as the link plus an offset in "
                f"its frame [m], tips={{{fname!r}: ({tip!r}, (x, y, z))}}"
            )
        independent = tuple(j for j in own if model.joints[j].nq == 1)
        mimic = tuple(j for j in own if model.joints[j].shortname() == "JointModelMimic")
        mine = {int(model.joints[j].idx_q) for j in independent}
        for j in mimic:
            if int(model.joints[j].idx_q) not in mine:
                leader = next(
                    k
                    for k in range(1, model.njoints)
                    if model.joints[k].nq == 1 and model.joints[k].idx_q == model.joints[j].idx_q
                )
                raise HandModelError(
                    f"finger {fname!r}: its mimic joint {model.names[j]!r} follows {model.names[leader]!r} of "
                    f"another finger; lock {model.names[leader]!r} (lock=[{model.names[leader]!r}]) or name other tips"
                )
        if not independent:
            raise HandModelError(
                f"finger {fname!r}: its tip {tip!r} is moved by mimic joints only; name the fingertips with tips=[...]"
            )
        radius, source = tip_radius(model, fid, facts.primitives if facts else {})
        sphere = sphere_at_contact(model, fid, facts.primitives if facts else {})
        fingers.append(
            Finger(
                name=fname,
                joint_names=tuple(model.names[j] for j in independent),
                joint_ids=independent,
                q_indices=tuple(int(model.joints[j].idx_q) for j in independent),
                contact_frame=tip,
                contact_frame_id=int(fid),
                tip_radius=radius,
                tip_radius_source=source,
                mimic_joint_names=tuple(model.names[j] for j in mimic),
                distal_joint_id=distal,
                closing_sign=_closing_sign(model, own, distal),
                tip_sphere=sphere,
            )
        )
    fingers.sort(key=lambda f: f.contact_frame_id)
    return fingers


def _build_model(xml: str, where: str, path: Path | None = None) -> tuple[pin.Model, UrdfFacts]:
    if is_mjcf(xml):  # MJCF through Pinocchio's MJCF parser (model/mjcf.py)
        model, facts = build_mjcf_model(xml, where, path)
    else:
        facts = read_urdf(xml, where)
        try:
            model = pin.buildModelFromXML(pinocchio_urdf(xml, where), mimic=True)  # urdfdom has nothing left to log
        except (RuntimeError, ValueError) as exc:
            raise HandModelError(f"{where}: Pinocchio cannot parse the URDF: {exc}") from exc
    for j in range(1, model.njoints):
        lo, hi = model.lowerPositionLimit[model.joints[j].idx_q], model.upperPositionLimit[model.joints[j].idx_q]
        if model.joints[j].nq == 1 and not (np.isfinite(lo) and np.isfinite(hi) and lo <= hi):
            raise HandModelError(f"{where}: joint {model.names[j]!r} has no finite limits ({lo}, {hi})")
    return model, facts


#: Longest string :func:`load_hand` takes as a file name (Linux's PATH_MAX, 4096 bytes).
MAX_PATH_CHARS = 4096


def _check_source(source: object) -> object:
    """The ``source`` of :func:`load_hand`, checked for type; a leading UTF-8 BOM dropped from text."""
    expected = "a built-in hand name, a URDF path, URDF text (str starting with '<') or HandParameters"
    if isinstance(source, bytes | bytearray):
        raise InvalidInput(f"source: expected {expected}, got bytes (decode them first: source.decode('utf-8'))")
    checks.instance("source", source, str | os.PathLike | HandParameters, expected)
    if not isinstance(source, str):
        return source
    if source[:1] in ("\ufffe", "\xff", "\xfe") or source[:2] in ("\xff\xfe", "\xfe\xff"):
        raise InvalidInput(
            "source: expected URDF text or a path, got text that starts with a UTF-16 byte-order mark "
            "(decode the file as UTF-16, or pass its path)"
        )
    text = source.removeprefix("\ufeff")
    if text.lstrip().startswith("<"):
        return text
    if len(text) > MAX_PATH_CHARS or "\0" in text:
        why = f"{len(text)} characters, more than {MAX_PATH_CHARS}" if len(text) > MAX_PATH_CHARS else "a NUL character"
        raise InvalidInput(
            f"source: expected {expected}; got a string that is neither URDF text nor a file name ({why})"
        )
    return text


def load_hand(
    source: str | os.PathLike[str] | HandParameters = "prototype",
    *,
    tips: Mapping[str, TipSpec] | Sequence[TipSpec] | None = None,
    lock: LockSpec | None = None,
) -> Hand:
    """Load a hand, as its URDF is written.

    Args:
        source: ``"prototype"`` (the paper's two-finger hand shipped with graspopt),
            ``"allegro-right"`` / ``"allegro-left"`` (from example-robot-data), a path to a
            URDF file, URDF text (a string starting with ``<``), an MJCF file or text (root
            ``<mujoco>``: :mod:`graspopt.model.mjcf`, fixed base), or the
            :class:`~graspopt.model.generator.HandParameters` of a generated hand.
        tips: The fingertip (contact) frames: a list, or finger name -> tip, each tip a frame
            name or ``(link, (x, y, z))``, a link plus an offset in its frame [m] (for a tip
            link that sits on the last joint). By default every leaf link carried by a joint
            is a fingertip, named after its link (built-in hands come with finger names).
        lock: Joints to fix: names (fixed at 0) or name -> value [rad, m for prismatic], e.g.
            a wrist; they leave ``q``. Mimic joints follow their leader, and a locked leader
            takes them along. See :mod:`graspopt.model.locking`.

    A UTF-8 byte-order mark before URDF text, or at the start of a file, is skipped; a file
    that starts with a UTF-16 mark is read as UTF-16.

    Raises:
        HandModelError: the URDF cannot be read or parsed, is over the size limits of
            :mod:`graspopt.model.urdf_checks`, is malformed (named), or has no usable finger:
            a finger on a moving or floating base, or with no joint of its own, or a tip on
            a joint; the message names the fix (``tips=``, ``lock=``).
        FrameNotFound: a named tip frame or locked joint, or a link a joint refers to, does
            not exist.
        InvalidInput: a malformed ``tips`` or ``lock``, or a lock value outside the joint's
            limits; a ``source`` of the wrong type (bytes: decode them first), text that starts
            with a UTF-16 mark, a string that is neither URDF text nor a possible file name
            (longer than :data:`MAX_PATH_CHARS`, or holding a NUL).
    """
    urdf: Path | None
    source = _check_source(source)
    params = None  # the generating parameters, kept only when the hand is exactly that hand
    if isinstance(source, HandParameters):
        params = source if tips is None else None
        source = hand_urdf(source)
    text = str(source) if not isinstance(source, str) else source
    if isinstance(source, str) and source.lstrip().startswith("<"):
        urdf, xml, where = None, source, ("<MJCF string>" if is_mjcf(source) else "<URDF string>")
    else:
        if isinstance(source, str) and source in BUILTIN_HANDS:
            relative, builtin_tips = BUILTIN_HANDS[source]
            urdf = PROTOTYPE_URDF if source == "prototype" else _example_robot_data_file(relative)
            params = PROTOTYPE if source == "prototype" and tips is None else None
            tips = builtin_tips if tips is None else tips
        else:
            try:
                urdf = Path(text).expanduser().resolve()
                is_file = urdf.is_file()
            except (OSError, ValueError) as exc:  # a name too long for the file system, a NUL
                raise HandModelError(f"no URDF file at {text[:200]!r}: {exc}") from None
            if not is_file:
                raise HandModelError(
                    f"no URDF file at {urdf}; give a path to a .urdf file or one of: {', '.join(BUILTIN_HANDS)}"
                )
        where = str(urdf)
        try:
            check_urdf_size(urdf.stat().st_size, where)
            raw = urdf.read_bytes()
            xml = raw.decode("utf-16") if raw[:2] in (b"\xff\xfe", b"\xfe\xff") else raw.decode("utf-8-sig")
        except (OSError, UnicodeDecodeError) as exc:
            raise HandModelError(f"{urdf}: cannot read the URDF: {exc}") from exc
    model, facts = _build_model(xml, where, urdf)
    narrow_mimic_limits(model, facts.mimics, facts.joint_limits, where)
    model = reduce_model(model, lock, facts.mimics)
    locked = lock_values(lock) if lock is not None else {}
    if params is None and urdf == PROTOTYPE_URDF.resolve() and tips is None:
        params = PROTOTYPE  # the shipped file is hand_urdf(PROTOTYPE) (tests/model/test_hand.py checks)
    if locked:
        params = None  # a locked hand is not the generated one any more (fewer joints)
    return Hand(model, _discover_fingers(model, tips, facts), urdf, locked, params)
