"""URDF text checked against urdfdom's rules in Python, so that urdfdom never writes to stderr.

Pinocchio parses a URDF with urdfdom, a C++ library that reports every malformed element
through console_bridge on the process's ``std::cerr`` (``Error: Malformed axis element for
joint [j] ... at line 586 in .../joint.cpp``) and then gives Pinocchio a bare "not a valid URDF
model", or silently drops the element. graspopt never redirects file descriptors, so the only
clean way is that urdfdom never meets what it would log about: :func:`pinocchio_urdf` checks
every rule of urdfdom's parser that can fail (the rules of ``urdf_parser/src/{model,joint,
link,pose}.cpp``, urdfdom 4-6, re-stated here), raising a :class:`~graspopt.errors.HandModelError`
that names the element, and hands Pinocchio the URDF without ``<visual>``, ``<collision>`` and
``<material>`` elements. Those three carry no kinematics or inertia (a :class:`pinocchio.Model`
does not hold them), so the model is the same and a mesh or colour that urdfdom cannot read
(an unsupported ``<capsule>``, a colour with three components) no longer matters.

Numbers follow urdfdom's ``strToDouble``: C++ stream syntax in the classic locale, leading
white space allowed, nothing after the number, finite (``nan``, ``inf``, ``1e400`` and
``0x1`` are refused). Vectors are split on spaces only, as urdfdom does.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET

from ..errors import HandModelError

__all__ = ["pinocchio_urdf"]

_NUMBER = re.compile(r"\s*[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?\Z")
_JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
_NOT_KINEMATIC = ("visual", "collision")


def _is_number(text: str) -> bool:
    return bool(_NUMBER.match(text)) and math.isfinite(float(text))


def _number(where: str, what: str, text: str | None, *, required: bool = False) -> None:
    if text is None:
        if required:
            raise HandModelError(f"{where}: {what} is missing; urdfdom requires it")
        return
    if not _is_number(text):
        raise HandModelError(f"{where}: {what}: expected a finite number, got {text!r}")


def _vector(where: str, what: str, text: str | None, n: int) -> None:
    if text is None:
        return
    pieces = [p for p in text.split(" ") if p]
    if len(pieces) != n or not all(_is_number(p) for p in pieces):
        raise HandModelError(f"{where}: {what}: expected {n} finite numbers separated by spaces, got {text!r}")


def _pose(where: str, element: ET.Element | None) -> None:
    if element is None:
        return
    _vector(where, "<origin xyz>", element.get("xyz"), 3)
    _vector(where, "<origin rpy>", element.get("rpy"), 3)
    _vector(where, "<origin quat_xyzw>", element.get("quat_xyzw"), 4)


def _version(where: str, text: str | None) -> None:
    if text is None:
        return
    match = re.fullmatch(r"(\d+)\.(\d+)", text.strip())
    if match is None or not (1, 0) <= (int(match[1]), int(match[2])) <= (1, 2):
        raise HandModelError(f"{where}: <robot version>: expected '1.0', '1.1' or '1.2', got {text!r}")


def _named(where: str, element: ET.Element) -> str:
    """``"<where>: link 'name'"`` for messages about a link or joint; its name is required."""
    name = element.get("name")
    if name is None:
        raise HandModelError(f"{where}: a <{element.tag}> has no name attribute")
    return f"{where}: {element.tag} {name!r}"


def _link(where: str, link: ET.Element) -> None:
    here = _named(where, link)
    inertial = link.find("inertial")
    if inertial is None:
        return
    _pose(here, inertial.find("origin"))
    mass = inertial.find("mass")
    if mass is None:
        raise HandModelError(f"{here}: <inertial> has no <mass value=...>")
    _number(here, "<mass value>", mass.get("value"), required=True)
    inertia = inertial.find("inertia")
    if inertia is None:
        raise HandModelError(f"{here}: <inertial> has no <inertia ixx=... izz=...>")
    for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
        _number(here, f"<inertia {key}>", inertia.get(key), required=True)


def _joint(where: str, joint: ET.Element) -> None:
    here = _named(where, joint)
    kind = joint.get("type")
    if kind not in _JOINT_TYPES:
        raise HandModelError(f"{here}: expected a type among {', '.join(_JOINT_TYPES)}, got {kind!r}")
    _pose(here, joint.find("origin"))
    axis = joint.find("axis")
    if axis is not None and kind not in ("fixed", "floating"):
        _vector(here, "<axis xyz>", axis.get("xyz"), 3)
    limit = joint.find("limit")
    if limit is not None:
        for key in ("lower", "upper"):
            _number(here, f"<limit {key}>", limit.get(key))
        for key in ("effort", "velocity"):
            _number(here, f"<limit {key}>", limit.get(key), required=True)
    elif kind in ("revolute", "prismatic"):
        raise HandModelError(f"{here} is {kind} but has no <limit> (lower, upper, effort, velocity)")
    safety = joint.find("safety_controller")
    if safety is not None:
        for key in ("soft_lower_limit", "soft_upper_limit", "k_position"):
            _number(here, f"<safety_controller {key}>", safety.get(key))
        _number(here, "<safety_controller k_velocity>", safety.get("k_velocity"), required=True)
    calibration = joint.find("calibration")
    if calibration is not None:
        for key in ("rising", "falling", "reference_position"):
            _number(here, f"<calibration {key}>", calibration.get(key))
    mimic = joint.find("mimic")
    if mimic is not None:
        if mimic.get("joint") is None:
            raise HandModelError(f"{here}: <mimic> names no joint (joint=...)")
        for key in ("multiplier", "offset"):
            _number(here, f"<mimic {key}>", mimic.get(key))
    dynamics = joint.find("dynamics")
    if dynamics is not None:
        if dynamics.get("damping") is None and dynamics.get("friction") is None:
            raise HandModelError(f"{here}: <dynamics> has neither damping nor friction")
        for key in ("damping", "friction"):
            _number(here, f"<dynamics {key}>", dynamics.get(key))


def _unique(where: str, what: str, names: list[str]) -> None:
    seen: set[str] = set()
    for n in names:
        if n in seen:
            raise HandModelError(f"{where}: two {what}s are named {n!r}; names must be unique")
        seen.add(n)


def pinocchio_urdf(xml: str, where: str) -> str:
    """Check a URDF against urdfdom's rules; return the text to give Pinocchio.

    Args:
        xml: The URDF text (well-formed XML with a ``<robot>`` root).
        where: The file or ``"<URDF string>"``, for messages.

    Returns:
        The URDF without ``<visual>``, ``<collision>`` and ``<material>`` elements (no
        kinematics or inertia in them), on which urdfdom has nothing to report.

    Raises:
        HandModelError: a rule of urdfdom's is broken; the message names the element, the
            attribute and the value.
    """
    root = ET.fromstring(xml)
    if root.get("name") is None:
        raise HandModelError(f"{where}: <robot> has no name attribute")
    _version(where, root.get("version"))
    links, joints = root.findall("link"), root.findall("joint")
    if not links:
        raise HandModelError(f"{where}: the URDF has no <link>")
    for link in links:
        _link(where, link)
    for joint in joints:
        _joint(where, joint)
    _unique(where, "link", [link.get("name", "") for link in links])
    _unique(where, "joint", [joint.get("name", "") for joint in joints])
    parents: dict[str, str] = {}
    for joint in joints:
        child = joint.find("child")
        link = "" if child is None else child.get("link", "")
        if link in parents:
            raise HandModelError(
                f"{where}: link {link!r} is the child of two joints, {parents[link]!r} and {joint.get('name')!r}"
            )
        parents[link] = joint.get("name", "")
    if all(link.get("name") in parents for link in links):
        raise HandModelError(f"{where}: every link has a parent joint, so there is no root link (a cycle?)")
    for material in root.findall("material"):
        root.remove(material)
    for link in links:
        for element in [e for e in link if e.tag in _NOT_KINEMATIC]:
            link.remove(element)
    return ET.tostring(root, encoding="unicode")
