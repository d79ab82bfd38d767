"""What a URDF must satisfy before Pinocchio parses it, and what graspopt reads from its text.

Pinocchio's URDF parser (urdfdom) says only "not a valid URDF model" for most mistakes,
segfaults on chains of ~4000 links and fills tens of GB of ``Data`` for trees of ~1000 joints
(issue 14 §2). So every URDF is read here first with :mod:`xml.etree.ElementTree` and refused
with a :class:`~graspopt.errors.HandModelError` naming the mistake when:

- it is larger than :data:`MAX_URDF_BYTES`, has more than :data:`MAX_LINKS` links or more
  than :data:`MAX_JOINTS` moving joints (checked before any parsing for the bytes, before Pinocchio for
  the counts), or declares XML entities (``<!ENTITY``: no URDF needs them, and they can expand
  without bound);
- it is not well-formed XML, has no ``<robot>`` root, names the same link or joint twice, or a
  joint refers to a link that does not exist; it has several root links;
- a revolute or prismatic joint has no ``<limit>``, or an ``<axis>`` without direction
  (``0 0 0``, ``0 1e-300 0``: shorter than :data:`MIN_AXIS_NORM`) or with a non-finite entry;
- a ``<mimic>`` names a joint that does not exist, itself, or another mimic joint, or has a
  zero or non-finite multiplier.

It also reads what Pinocchio's model does not keep: the ``<mimic>`` couplings and each link's
collision primitives (for the fingertip radius).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Iterable
from dataclasses import dataclass

from ..errors import FrameNotFound, HandModelError

__all__ = [
    "MAX_JOINTS",
    "MAX_LINKS",
    "MAX_URDF_BYTES",
    "MIN_AXIS_NORM",
    "CollisionPrimitive",
    "MimicCoupling",
    "UrdfFacts",
    "check_urdf_size",
    "read_urdf",
    "xml_root",
]

#: Largest URDF accepted [bytes]: 2 MiB. The largest hand URDFs we know (a Shadow hand with
#: its arm, 200 kB; the 5-finger Dexmate F5D6, 13 kB; Allegro, 21 kB) are far below it.
MAX_URDF_BYTES = 2 * 1024 * 1024

#: Most moving joints accepted (revolute, prismatic, continuous, floating, planar): 64. The
#: hands we know have 16 (Allegro) to ~30 (Shadow, with its wrist); with an arm ~45.
#: Pinocchio's ``Data`` grows with the cube of a chain's length: on the development machine a
#: 64-joint chain's ``createData`` took 36 ms and 18 MB, 200 joints 1.2 s and ~600 MB, and a
#: 1000-joint tree fills 23 GB (issue 14 §2).
MAX_JOINTS = 64

#: Most links accepted: 512 (fixed joints, sensor and cover links cost Pinocchio only frames);
#: its parser segfaults on a chain of ~4000 links (issue 14 §2).
MAX_LINKS = 512

#: Shortest joint axis accepted: URDF axes are unit vectors, rounded at worst to a few
#: decimals; a norm below 1e-6 is a missing axis, not a rounding.
MIN_AXIS_NORM = 1e-6

_MOVING = ("revolute", "continuous", "prismatic")


@dataclass(frozen=True)
class MimicCoupling:
    """A URDF ``<mimic>``: ``q_follower = multiplier · q_leader + offset`` [rad or m]."""

    follower: str
    leader: str
    multiplier: float
    offset: float


@dataclass(frozen=True)
class CollisionPrimitive:
    """A sphere, capsule or cylinder of a link's ``<collision>``.

    Attributes:
        link: The link it belongs to.
        kind: ``"sphere"``, ``"capsule"`` or ``"cylinder"``.
        radius: Its radius [m].
        centre: Its origin in the link's frame [m].
    """

    link: str
    kind: str
    radius: float
    centre: tuple[float, float, float]


@dataclass(frozen=True)
class UrdfFacts:
    """What graspopt reads from the URDF text besides Pinocchio's model.

    Attributes:
        links: Link names, in file order.
        leaf_links: The links that are no joint's parent, in file order.
        joint_limits: Moving joint -> (lower, upper) as written [rad or m] (continuous
            joints: none).
        mimics: Follower joint -> its coupling.
        primitives: Link -> its collision spheres, capsules and cylinders.
    """

    links: tuple[str, ...]
    leaf_links: tuple[str, ...]
    joint_limits: dict[str, tuple[float, float]]
    mimics: dict[str, MimicCoupling]
    primitives: dict[str, tuple[CollisionPrimitive, ...]]


def check_urdf_size(n_bytes: int, where: str) -> None:
    """Refuse a URDF over :data:`MAX_URDF_BYTES`, before reading it."""
    if n_bytes > MAX_URDF_BYTES:
        raise HandModelError(
            f"{where}: the URDF has {n_bytes} bytes; graspopt reads at most {MAX_URDF_BYTES} bytes "
            f"(graspopt.model.urdf_checks.MAX_URDF_BYTES): is this a hand?"
        )


def xml_root(xml: str, where: str, kind: str, tag: str) -> ET.Element:
    """The root element of a hand's XML text (``kind`` "URDF" or "MJCF", root ``tag``), checked.

    Refuses, by name: text over :data:`MAX_URDF_BYTES`, XML entities, XML that is not
    well-formed and a root element other than ``<tag>``.
    """
    check_urdf_size(len(xml.encode("utf-8", errors="replace")), where)
    if "<!ENTITY" in xml:
        raise HandModelError(f"{where}: the {kind} declares XML entities (<!ENTITY ...>); write the values out")
    try:
        root = ET.fromstring(xml)
    except ET.ParseError as exc:
        raise HandModelError(f"{where}: not well-formed XML: {exc}") from None
    if root.tag != tag:
        raise HandModelError(f"{where}: expected a <{tag}> root element, got <{root.tag}>")
    return root


def _floats(text: str | None, n: int, what: str, where: str) -> tuple[float, ...] | None:
    if text is None:
        return None
    try:
        values = tuple(float(v) for v in text.split())
    except ValueError:
        raise HandModelError(f"{where}: {what} is {text!r}; expected {n} numbers") from None
    if len(values) != n:
        raise HandModelError(f"{where}: {what} is {text!r}; expected {n} numbers")
    return values


def _unique(names: Iterable[str], kind: str, where: str) -> list[str]:
    seen: set[str] = set()
    out = []
    for name in names:
        if name in seen:
            raise HandModelError(f"{where}: two {kind}s are named {name!r}; every {kind} needs its own name")
        seen.add(name)
        out.append(name)
    return out


def _primitives(link: ET.Element, where: str) -> tuple[CollisionPrimitive, ...]:
    name = link.get("name", "")
    out = []
    for collision in link.findall("collision"):
        geometry = collision.find("geometry")
        if geometry is None:
            continue
        origin = collision.find("origin")
        xyz = _floats(None if origin is None else origin.get("xyz"), 3, f"link {name!r} collision origin", where)
        for kind in ("sphere", "capsule", "cylinder"):
            shape = geometry.find(kind)
            if shape is None:
                continue
            radius = _floats(shape.get("radius"), 1, f"link {name!r} collision {kind} radius", where)
            if radius is None or not (math.isfinite(radius[0]) and radius[0] > 0):
                raise HandModelError(
                    f"{where}: link {name!r} has a collision {kind} of radius {shape.get('radius')!r}; "
                    "expected a finite radius > 0 [m]"
                )
            centre = (0.0, 0.0, 0.0) if xyz is None else (xyz[0], xyz[1], xyz[2])
            out.append(CollisionPrimitive(name, kind, radius[0], centre))
    return tuple(out)


def _check_joint(joint: ET.Element, links: set[str], where: str) -> tuple[float, float] | None:
    """Check one joint; return its (lower, upper) if it is revolute or prismatic."""
    name = joint.get("name", "")
    for role in ("parent", "child"):
        element = joint.find(role)
        link = "" if element is None else element.get("link", "")
        if link not in links:
            raise FrameNotFound(f"{where}: joint {name!r}: {role} link", link, links)
    kind = joint.get("type", "")
    if kind not in _MOVING:
        return None
    axis_el = joint.find("axis")
    axis = _floats(None if axis_el is None else axis_el.get("xyz"), 3, f"joint {name!r} <axis xyz>", where)
    if axis is not None:
        norm = math.sqrt(sum(a * a for a in axis)) if all(math.isfinite(a) for a in axis) else math.nan
        if not norm >= MIN_AXIS_NORM:  # also catches NaN
            raise HandModelError(
                f"{where}: joint {name!r} has <axis xyz={axis_el.get('xyz')!r}> (length {norm:.3g}), which has "  # type: ignore[union-attr]
                f"no direction; give a unit axis such as '0 1 0' (shortest accepted: {MIN_AXIS_NORM})"
            )
    if kind == "continuous":
        return None
    limit = joint.find("limit")
    if limit is None:
        raise HandModelError(f"{where}: joint {name!r} is {kind} but has no <limit> (lower, upper, effort, velocity)")
    lo = _floats(limit.get("lower", "0"), 1, f"joint {name!r} lower limit", where)
    hi = _floats(limit.get("upper", "0"), 1, f"joint {name!r} upper limit", where)
    return (lo[0], hi[0])  # type: ignore[index]


def _mimics(root: ET.Element, moving: dict[str, str], where: str) -> dict[str, MimicCoupling]:
    out = {}
    for joint in root.findall("joint"):
        mimic = joint.find("mimic")
        name = joint.get("name", "")
        if mimic is None or name not in moving:
            continue
        leader = mimic.get("joint", "")
        if leader not in moving:
            raise FrameNotFound(f"{where}: joint {name!r}: <mimic joint>", leader, moving)
        if leader == name:
            raise HandModelError(f"{where}: joint {name!r} mimics itself; name another joint in <mimic joint>")
        mult = _floats(mimic.get("multiplier", "1"), 1, f"joint {name!r} mimic multiplier", where)
        off = _floats(mimic.get("offset", "0"), 1, f"joint {name!r} mimic offset", where)
        m, o = mult[0], off[0]  # type: ignore[index]
        if not (math.isfinite(m) and math.isfinite(o)) or m == 0.0:
            raise HandModelError(
                f"{where}: joint {name!r} mimics {leader!r} with multiplier {m} and offset {o}; expected finite "
                "values and a non-zero multiplier (a zero multiplier fixes the joint: make it 'fixed')"
            )
        if moving[name] != moving[leader] and "continuous" not in (moving[name], moving[leader]):
            raise HandModelError(
                f"{where}: joint {name!r} ({moving[name]}) mimics {leader!r} ({moving[leader]}); "
                "graspopt couples joints of one kind"
            )
        out[name] = MimicCoupling(name, leader, m, o)
    for coupling in out.values():
        if coupling.leader in out:
            raise HandModelError(
                f"{where}: joint {coupling.follower!r} mimics {coupling.leader!r}, itself a mimic joint of "
                f"{out[coupling.leader].leader!r}; make {coupling.follower!r} mimic {out[coupling.leader].leader!r} "
                "directly"
            )
    return out


def read_urdf(xml: str, where: str) -> UrdfFacts:
    """Check a URDF's text before Pinocchio parses it, and read what its model does not keep.

    Args:
        xml: The URDF text.
        where: The file name or ``"<URDF string>"``, for messages.

    Raises:
        HandModelError: one of the mistakes in this module's docstring, named.
        FrameNotFound: a joint or a ``<mimic>`` refers to a link or joint that does not exist.
    """
    root = xml_root(xml, where, "URDF", "robot")
    link_elements = root.findall("link")
    joint_elements = root.findall("joint")
    n_moving = sum(1 for joint in joint_elements if joint.get("type", "") != "fixed")
    counts = ((len(link_elements), "links", MAX_LINKS), (n_moving, "moving joints", MAX_JOINTS))
    for count, kind, most in counts:
        if count > most:
            raise HandModelError(
                f"{where}: the URDF has {count} {kind}; graspopt loads hands of at most {most} "
                f"(graspopt.model.urdf_checks.MAX_{kind.split()[-1].upper()}): is this a hand?"
            )
    links = _unique((link.get("name", "") for link in link_elements), "link", where)
    _unique((joint.get("name", "") for joint in joint_elements), "joint", where)
    link_set = set(links)
    limits = {}
    moving = {}
    for joint in joint_elements:
        bounds = _check_joint(joint, link_set, where)
        if joint.get("type", "") in _MOVING:
            moving[joint.get("name", "")] = joint.get("type", "")
        if bounds is not None:
            limits[joint.get("name", "")] = bounds
    children = {child.get("link", "") for child in root.findall("joint/child")}
    roots = sorted(link_set - children)
    if len(roots) > 1:
        raise HandModelError(
            f"{where}: links {', '.join(map(repr, roots))} have no parent joint; "
            "a URDF has exactly one root link (is a joint missing?)"
        )
    parents = {parent.get("link", "") for parent in root.findall("joint/parent")}
    return UrdfFacts(
        links=tuple(links),
        leaf_links=tuple(link for link in links if link not in parents),
        joint_limits=limits,
        mimics=_mimics(root, moving, where),
        primitives={link.get("name", ""): _primitives(link, where) for link in link_elements},
    )
