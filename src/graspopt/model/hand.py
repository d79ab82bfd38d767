"""The hand model: a URDF loaded by Pinocchio, its fingers and their contact frames.

Frames: the world frame W is the root frame of the URDF (the palm). ``q`` is always the whole
hand's configuration in Pinocchio's order (``hand.joint_names``); finger-level values are
``q[finger.q_indices]`` in ``finger.joint_names`` order.

Fingers are found from the kinematic tree: each leaf link (a link with no child) carried by at
least one actuated joint is a fingertip, its frame is the finger's contact frame, and the
finger's joints are the joints that support it and no other fingertip. Third-party hands can
name their tip links explicitly; the Allegro hands from example-robot-data come with names.
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from importlib import metadata
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..errors import FrameNotFound, HandModelError, InvalidInput, UnsupportedFingerStructure
from .generator import PROTOTYPE_URDF, HandParameters, hand_urdf
from .structure import PaperFinger, analyse_paper_finger, joint_axis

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
    """

    name: str
    joint_names: tuple[str, ...]
    joint_ids: tuple[int, ...]
    q_indices: tuple[int, ...]
    contact_frame: str
    contact_frame_id: int


class Hand:
    """A robot hand on Pinocchio, with its fingers.

    Build it with :func:`load_hand`. The hand is immutable; methods that take ``q`` run
    forward kinematics on a private ``pinocchio.Data``.

    Attributes:
        model: The Pinocchio model.
        urdf: Absolute path of the URDF, or ``None`` for a hand built from a string.
        fingers: The fingers, in the order of their contact frames in the model.
    """

    def __init__(self, model: pin.Model, fingers: Sequence[Finger], urdf: Path | None = None) -> None:
        self.model = model
        self.urdf = urdf
        self.fingers: tuple[Finger, ...] = tuple(fingers)
        self._data = model.createData()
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
        """Lower joint limits, in the order of ``q`` [rad]."""
        return np.array(self.model.lowerPositionLimit)

    @property
    def upper(self) -> np.ndarray:
        """Upper joint limits, in the order of ``q`` [rad]."""
        return np.array(self.model.upperPositionLimit)

    def neutral(self) -> np.ndarray:
        """The configuration in the middle of every joint's limits [rad]."""
        return 0.5 * (self.lower + self.upper)

    def finger(self, finger: str | Finger) -> Finger:
        """The finger of that name (a :class:`Finger` passes through)."""
        if isinstance(finger, Finger):
            return finger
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
            try:
                out[f.name] = analyse_paper_finger(self.model, f.name, f.joint_ids, f.contact_frame_id)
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
        arr = np.asarray(q, dtype=float)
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
    def _fk(self, q: np.ndarray) -> pin.Data:
        pin.framesForwardKinematics(self.model, self._data, q)
        return self._data

    def frame_placement(self, frame: str, q: object) -> pin.SE3:
        """Placement of a frame in the world frame at ``q`` (a copy)."""
        if not self.model.existFrame(frame):
            raise FrameNotFound("frame", frame, [f.name for f in self.model.frames])
        data = self._fk(self.check_q(q))
        return pin.SE3(data.oMf[self.model.getFrameId(frame)])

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
        J = pin.computeFrameJacobian(self.model, self._data, qq, f.contact_frame_id, pin.LOCAL_WORLD_ALIGNED)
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
        data = self._fk(self.check_q(q))
        d = data.oMf[f.contact_frame_id].translation - data.oMi[f.joint_ids[-1]].translation
        n = float(np.linalg.norm(d))
        if n < 1e-9:
            raise UnsupportedFingerStructure(
                f.name, f.joint_names[-1], "coincides with the contact frame (zero-length distal link)"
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
        the last joint flexes towards: ``n = a × d`` with ``a`` the last joint's axis and ``d``
        the distal direction. On a paper-structured finger this is ``sin ω e_x − cos ω e_z``,
        the finger's front, which faces the grasped object.
        """
        f = self.finger(finger)
        data = self._fk(self.check_q(q))
        j = f.joint_ids[-1]
        a = data.oMi[j].rotation @ joint_axis(self.model, j)
        n = np.cross(a, self.distal_direction(f, q))
        return n / np.linalg.norm(n)

    def __repr__(self) -> str:
        src = self.urdf.name if self.urdf else "<string>"
        return f"Hand({src!r}, fingers={[f.name for f in self.fingers]}, nq={self.nq})"


def _discover_fingers(model: pin.Model, tips: Mapping[str, str] | Sequence[str] | None) -> list[Finger]:
    frames = model.frames
    if tips is None:
        has_child = {fr.parentFrame for fr in frames}
        leaf = [
            i
            for i, fr in enumerate(frames)
            if fr.type == pin.FrameType.BODY and i not in has_child and fr.parentJoint != 0
        ]
        # A generated hand's tips are "<finger>_contact"; other leaf links keep their name.
        named = {frames[i].name.removesuffix("_contact") or frames[i].name: frames[i].name for i in leaf}
    elif isinstance(tips, Mapping):
        named = dict(tips)
    else:
        named = {t: t for t in tips}
    if not named:
        raise HandModelError("the URDF has no fingertip: no leaf link is carried by a joint")
    ids = {}
    for fname, frame in named.items():
        if not model.existFrame(frame):
            raise FrameNotFound("tip frame", frame, [fr.name for fr in frames])
        ids[fname] = model.getFrameId(frame)
    supports = {k: [j for j in model.supports[frames[i].parentJoint] if j != 0] for k, i in ids.items()}
    fingers = []
    for fname, fid in ids.items():
        others = {j for k, s in supports.items() if k != fname for j in s}
        joints = tuple(j for j in supports[fname] if j not in others)
        if not joints:
            raise HandModelError(f"finger {fname!r}: its tip {frames[fid].name!r} has no joint of its own")
        for j in joints:
            if model.joints[j].nq != 1:
                raise HandModelError(
                    f"finger {fname!r}: joint {model.names[j]!r} is a {model.joints[j].shortname()}; "
                    "finger joints must have one coordinate (revolute or prismatic)"
                )
        fingers.append(
            Finger(
                name=fname,
                joint_names=tuple(model.names[j] for j in joints),
                joint_ids=joints,
                q_indices=tuple(int(model.joints[j].idx_q) for j in joints),
                contact_frame=frames[fid].name,
                contact_frame_id=int(fid),
            )
        )
    fingers.sort(key=lambda f: f.contact_frame_id)
    return fingers


def _check_urdf_text(xml: str, where: str) -> None:
    """Name what is wrong in the malformed URDFs Pinocchio only calls "not a valid URDF model"."""
    try:
        root = ET.fromstring(xml)
    except ET.ParseError as exc:
        raise HandModelError(f"{where}: not well-formed XML: {exc}") from None
    if root.tag != "robot":
        raise HandModelError(f"{where}: expected a <robot> root element, got <{root.tag}>")
    links = {link.get("name", "") for link in root.findall("link")}
    for joint in root.findall("joint"):
        name = joint.get("name", "")
        for role in ("parent", "child"):
            element = joint.find(role)
            link = "" if element is None else element.get("link", "")
            if link not in links:
                raise FrameNotFound(f"{where}: joint {name!r}: {role} link", link, links)
        kind = joint.get("type", "")
        if kind in ("revolute", "prismatic") and joint.find("limit") is None:
            raise HandModelError(
                f"{where}: joint {name!r} is {kind} but has no <limit> (lower, upper, effort, velocity)"
            )
    children = {child.get("link", "") for child in root.findall("joint/child")}
    roots = sorted(links - children)
    if len(roots) > 1:
        raise HandModelError(
            f"{where}: links {', '.join(map(repr, roots))} have no parent joint; "
            "a URDF has exactly one root link (is a joint missing?)"
        )


def _build_model(xml: str, where: str) -> pin.Model:
    _check_urdf_text(xml, where)
    try:
        model = pin.buildModelFromXML(xml)
    except (RuntimeError, ValueError) as exc:
        raise HandModelError(f"{where}: Pinocchio cannot parse the URDF: {exc}") from exc
    for j in range(1, model.njoints):
        lo, hi = model.lowerPositionLimit[model.joints[j].idx_q], model.upperPositionLimit[model.joints[j].idx_q]
        if model.joints[j].nq == 1 and not (np.isfinite(lo) and np.isfinite(hi) and lo <= hi):
            raise HandModelError(f"{where}: joint {model.names[j]!r} has no finite limits ({lo}, {hi})")
    return model


def load_hand(
    source: str | os.PathLike[str] | HandParameters = "prototype",
    *,
    tips: Mapping[str, str] | Sequence[str] | None = None,
) -> Hand:
    """Load a hand.

    Args:
        source: ``"prototype"`` (the paper's two-finger hand shipped with graspopt),
            ``"allegro-right"`` / ``"allegro-left"`` (from example-robot-data), a path to a
            URDF file, URDF text (a string starting with ``<``), or the
            :class:`~graspopt.model.generator.HandParameters` of a generated hand.
        tips: The fingertip (contact) frames: a list of frame names, or finger name -> frame
            name. By default every leaf link carried by a joint is a fingertip, named after its
            link (built-in hands come with finger names).

    Raises:
        HandModelError: the URDF cannot be read or parsed, or has no usable finger.
        FrameNotFound: a named tip frame, or a link a joint refers to, does not exist.
    """
    urdf: Path | None
    if isinstance(source, HandParameters):
        source = hand_urdf(source)
    text = str(source) if not isinstance(source, str) else source
    if isinstance(source, str) and source.lstrip().startswith("<"):
        urdf, xml, where = None, source, "<URDF string>"
    else:
        if isinstance(source, str) and source in BUILTIN_HANDS:
            relative, builtin_tips = BUILTIN_HANDS[source]
            urdf = PROTOTYPE_URDF if source == "prototype" else _example_robot_data_file(relative)
            tips = builtin_tips if tips is None else tips
        else:
            urdf = Path(text).expanduser().resolve()
            if not urdf.is_file():
                raise HandModelError(
                    f"no URDF file at {urdf}; give a path to a .urdf file or one of: {', '.join(BUILTIN_HANDS)}"
                )
        try:
            xml = urdf.read_text()
        except (OSError, UnicodeDecodeError) as exc:
            raise HandModelError(f"{urdf}: cannot read the URDF: {exc}") from exc
        where = str(urdf)
    model = _build_model(xml, where)
    return Hand(model, _discover_fingers(model, tips), urdf)
