"""Paper-structured hands generated from parameters, written as URDF with yourdfpy.

A generated hand has ``n_fingers`` identical fingers on a circle of radius ``base_radius``
around the palm's z axis, each facing the palm centre. Every finger has the structure of
the paper (section IV, Fig. 6): joint 1 turns about the finger base's z axis (out of plane,
θ1); joints 2–4 turn about the yawed y axis (θ2, θ3, θ4) and carry the links L2, L3, L4,
which at zero angles stand along +z. A fixed frame ``<finger>_contact`` sits at the far end
of L4: the centre of the fingertip's clearance sphere (model.md).

Frames: world W = palm frame, z up out of the palm. Finger ``k`` has its base at angle
``a_k = π + 2πk/n`` on the circle, yawed by ``a_k + π`` so its x axis points at the palm
centre. For two fingers, finger A sits at x = −base_radius and faces +x, finger B sits at
x = +base_radius and faces −x: the paper's two fingers facing each other, both finger
planes being the world XZ plane at θ1 = 0.

Positive θ2..θ4 flex the finger towards the palm centre (a right-handed turn about the
finger's +y moves +z towards +x). The fingertip pad faces the palm centre.

The prototype's numbers (:data:`PROTOTYPE`) are our choice — the paper gives no dimensions —
and each one says why next to it.
"""

from __future__ import annotations

import math
import os
import string
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # imported where a URDF is generated: yourdfpy brings trimesh and scipy (0.5 s)
    import yourdfpy

from .. import checks
from ..errors import InvalidInput

__all__ = ["PROTOTYPE", "PROTOTYPE_URDF", "HandParameters", "finger_names", "hand_urdf", "write_hand_urdf"]

#: The prototype hand's URDF, shipped inside the package; ``urdf/two_finger_hand.urdf`` at the
#: repository's top level is a link to it.
PROTOTYPE_URDF = Path(__file__).resolve().parent / "urdf" / "two_finger_hand.urdf"

_DEG = math.pi / 180.0


@dataclass(frozen=True)
class HandParameters:
    """The parameters of a generated hand. Lengths in metres, angles in radians.

    Attributes:
        name: Robot name written into the URDF.
        n_fingers: Number of identical fingers around the palm (>= 2).
        base_radius: Distance from the palm centre to each finger's joint-1 axis [m].
        l1: Offset along the yaw axis from joint 1 to joint 2 [m].
        l2: Proximal link L2, joint 2 to joint 3 [m].
        l3: Middle link L3, joint 3 to joint 4 [m].
        l4: Distal link L4, joint 4 to the contact point [m].
        fingertip_radius: Radius of the fingertip pad (visual/collision geometry) [m].
        link_radius: Radius of the cylinder drawn for each link [m].
        density: Density used for the links' inertias [kg/m^3].
        limits: ``(lower, upper)`` of joints 1..4 [rad].
        effort: Joint effort limit written to the URDF [N m].
        velocity: Joint velocity limit written to the URDF [rad/s].

    Variants for testing the loading of real hands (the defaults write the prototype's
    URDF byte for byte):

    Attributes:
        wrist: Put the palm on a revolute ``wrist`` joint (about x, ±90°) under a root link
            ``base``: every finger then sits on a moving base (load with ``lock=["wrist"]``).
        mimic_distal: If set, joint 4 of every finger mimics joint 3 with this multiplier
            (``<mimic>``, offset 0): the fingers have 3 independent joints.
        finger_joints: 4 (the paper's), or 3: joint ``fixed_joint`` is written as a fixed joint.
        fixed_joint: Which joint a three-joint finger fixes (at 0): 1, the yaw (a planar finger),
            or 2..4, a flexion joint (the yaw kept: e.g. 4, a fixed distal joint).
        thumb: Finger A faces the other fingers, which stand side by side along y, spaced by
            ``finger_spacing``, on the opposite side of the palm (a thumb opposing them).
        finger_spacing: Distance between neighbouring opposed fingers with ``thumb`` [m].
        tip_on_joint: Write no ``<finger>_contact`` link: the fingertip pad belongs to link 4,
            whose frame sits on joint 4 (load with ``tips={f: (f"{f}_link4", (0, 0, l4))}``).
        angle_decimals: If set, joints 2–4 are written in frames turned by ±π/2 about z,
            cut to this many decimals (``1.5707`` for π/2), their axes alternating x and
            y: the flexion axes are then parallel only to within the rounding (~1e-4 rad).
        mirrored: Write the flexion axes (joints 2–4) as ``0 -1 0`` and negate their limits:
            the same hand in the opposite sign convention.
    """

    name: str = "two_finger_hand"
    n_fingers: int = 2
    base_radius: float = 0.075
    l1: float = 0.020
    l2: float = 0.050
    l3: float = 0.040
    l4: float = 0.030
    fingertip_radius: float = 0.010
    link_radius: float = 0.008
    density: float = 1240.0
    limits: tuple[tuple[float, float], ...] = field(
        default=(
            (-60 * _DEG, 60 * _DEG),
            (-45 * _DEG, 90 * _DEG),
            (-20 * _DEG, 120 * _DEG),
            (-120 * _DEG, 20 * _DEG),
        )
    )
    effort: float = 1.5
    velocity: float = 6.0
    wrist: bool = False
    mimic_distal: float | None = None
    finger_joints: int = 4
    fixed_joint: int = 1
    thumb: bool = False
    finger_spacing: float = 0.035
    tip_on_joint: bool = False
    angle_decimals: int | None = None
    mirrored: bool = False

    def __post_init__(self) -> None:
        checks.instance("name", self.name, str, "a robot name (str)")
        if not (isinstance(self.n_fingers, int) and self.n_fingers >= 2):
            raise InvalidInput(f"n_fingers: expected an integer >= 2, got {self.n_fingers!r}")
        for key in ("base_radius", "l2", "l3", "l4", "fingertip_radius", "link_radius", "density"):
            checks.positive(key, getattr(self, key))
        checks.non_negative("l1", self.l1)
        if isinstance(self.limits, str | bytes) or not isinstance(self.limits, Sequence) or len(self.limits) != 4:
            raise InvalidInput(f"limits: expected 4 (lower, upper) pairs, got {checks.describe(self.limits)}")
        for i, limit in enumerate(self.limits, start=1):
            lo, hi = checks.pair(f"limits of joint {i}", limit, "rad")
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise InvalidInput(f"limits of joint {i}: expected finite lower < upper, got ({lo}, {hi})")
        if self.finger_joints not in (3, 4):
            raise InvalidInput(f"finger_joints: expected 3 or 4, got {self.finger_joints!r}")
        if isinstance(self.fixed_joint, bool) or self.fixed_joint not in (1, 2, 3, 4):
            raise InvalidInput(f"fixed_joint: expected 1, 2, 3 or 4, got {self.fixed_joint!r}")
        if self.finger_joints == 3 and self.fixed_joint == 4 and self.mimic_distal is not None:
            raise InvalidInput("fixed_joint=4 with mimic_distal: the distal joint cannot be fixed and coupled at once")
        if self.mimic_distal is not None and not (math.isfinite(self.mimic_distal) and self.mimic_distal != 0):
            raise InvalidInput(
                f"mimic_distal: expected a finite non-zero multiplier or None, got {self.mimic_distal!r}"
            )
        if self.angle_decimals is not None and not (isinstance(self.angle_decimals, int) and self.angle_decimals >= 1):
            raise InvalidInput(f"angle_decimals: expected an integer >= 1 or None, got {self.angle_decimals!r}")
        if not (math.isfinite(self.finger_spacing) and self.finger_spacing > 0):
            raise InvalidInput(f"finger_spacing: expected a finite value > 0, got {self.finger_spacing!r}")

    def with_(self, **changes: object) -> HandParameters:
        """Return a copy with some parameters changed (validated again)."""
        return replace(self, **changes)  # type: ignore[arg-type]


# The prototype: the paper's two-finger hand (Fig. 6) has no published dimensions.
# - l2, l3, l4 = 50, 40, 30 mm: a human-index-like 5:4:3 ratio at about 1.3x human size, so
#   that the two fingers can hold the 70 mm sphere of the experiments with the middle
#   phalanx bent well inside its range.
# - l1 = 20 mm: room for the out-of-plane motor below the flexion joints (as in Fig. 6).
# - base_radius = 75 mm: with the distal phalanges parallel (vertical) and the fingertips on
#   the 70 mm sphere's equator, each contact lies 40 mm inboard of its finger's base; at the
#   start height that `grasp.initial_grasp` picks (COM 105.5 mm above the bases) each wrist
#   (joint 4) sits mid-way in the L2-L3 annulus [10, 90] mm, and every task of Fig. 10
#   (+20 mm along x, +15 mm along z, 15 deg about y, and 15 deg with +10 mm along z) stays
#   inside the joint limits below (tests/test_tasks.py checks it).
# - fingertip_radius = 10 mm: the paper's pads are semi-cylinders as wide as the distal link
#   (Fig. 6, Fig. 11); a 10 mm radius covers the 16 mm wide link.
# - limits: θ1 ±60° covers the widest θ1 domain of Table I (±42°); θ2 [-45°, 90°],
#   θ3 [-20°, 120°], θ4 [-120°, 20°] are the ranges of a flexing finger (θ3 > 0 is the
#   paper's used "second" elbow branch), which keep the other elbow branch out of reach.
# - density 1240 kg/m^3: PLA, the usual material of a 3-D printed prototype (NatureWorks
#   Ingeo 4043D datasheet, 1.24 g/cm^3); effort 1.5 N m and velocity 6 rad/s: a small DC
#   gear motor of the kind the paper uses (8 direct-driven motors).
PROTOTYPE = HandParameters()


def finger_names(n_fingers: int) -> list[str]:
    """Names of the fingers of a generated hand: ``A``, ``B``, ``C`` and so on."""
    if n_fingers > len(string.ascii_uppercase):
        raise InvalidInput(f"n_fingers: at most {len(string.ascii_uppercase)}, got {n_fingers}")
    return list(string.ascii_uppercase[:n_fingers])


def _origin(xyz: tuple[float, float, float], yaw: float = 0.0, exact: bool = False) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    T = np.array([[c, -s, 0, xyz[0]], [s, c, 0, xyz[1]], [0, 0, 1, xyz[2]], [0, 0, 0, 1]])
    # Rounded so the file does not carry 1e-17 noise from cos(pi); ``exact`` keeps the yaw as given.
    return T + 0.0 if exact else np.round(T, 12) + 0.0


def _cylinder_link(name: str, length: float, p: HandParameters, rgba: tuple[float, ...]) -> yourdfpy.Link:
    """A link drawn as a cylinder along +z from its joint, with that solid's inertia."""
    import yourdfpy

    r = p.link_radius
    mass = p.density * math.pi * r * r * length
    ixx = mass * (3 * r * r + length * length) / 12.0
    izz = mass * r * r / 2.0
    at_mid = _origin((0.0, 0.0, length / 2.0))
    geometry = yourdfpy.Geometry(cylinder=yourdfpy.Cylinder(radius=r, length=length))
    material = yourdfpy.Material(name=f"{name}_color", color=yourdfpy.Color(rgba=np.array(rgba)))
    return yourdfpy.Link(
        name=name,
        inertial=yourdfpy.Inertial(origin=at_mid, mass=mass, inertia=np.diag([ixx, ixx, izz])),
        visuals=[yourdfpy.Visual(name=f"{name}_visual", origin=at_mid, geometry=geometry, material=material)],
        collisions=[yourdfpy.Collision(name=f"{name}_collision", origin=at_mid, geometry=geometry)],
    )


def _fingertip_link(name: str, p: HandParameters, at: float = 0.0) -> yourdfpy.Link:
    """The soft fingertip pad: a sphere of ``fingertip_radius`` behind the contact point.

    ``at``: height of the contact point along the link's z [m] (0: the link's origin).
    """
    import yourdfpy

    r = p.fingertip_radius
    mass = p.density * 4.0 / 3.0 * math.pi * r**3
    i = 2.0 / 5.0 * mass * r * r
    # The pad surface passes through the contact point; its centre lies r behind it.
    centre = _origin((-r, 0.0, at))
    geometry = yourdfpy.Geometry(sphere=yourdfpy.Sphere(radius=r))
    material = yourdfpy.Material(name=f"{name}_color", color=yourdfpy.Color(rgba=np.array((0.2, 0.6, 0.9, 1.0))))
    return yourdfpy.Link(
        name=name,
        inertial=yourdfpy.Inertial(origin=centre, mass=mass, inertia=np.diag([i, i, i])),
        visuals=[yourdfpy.Visual(name=f"{name}_visual", origin=centre, geometry=geometry, material=material)],
        collisions=[yourdfpy.Collision(name=f"{name}_collision", origin=centre, geometry=geometry)],
    )


def _robot(p: HandParameters) -> yourdfpy.Robot:
    import yourdfpy

    palm_size = (2.0 * p.base_radius + 0.03, 0.06, 0.01)
    palm_geom = yourdfpy.Geometry(box=yourdfpy.Box(size=np.array(palm_size)))
    palm_mass = p.density * palm_size[0] * palm_size[1] * palm_size[2]
    below = _origin((0.0, 0.0, -palm_size[2] / 2.0))
    sx, sy, sz = palm_size
    palm = yourdfpy.Link(
        name="palm",
        inertial=yourdfpy.Inertial(
            origin=below,
            mass=palm_mass,
            inertia=np.diag(
                [
                    palm_mass * (sy**2 + sz**2) / 12.0,
                    palm_mass * (sx**2 + sz**2) / 12.0,
                    palm_mass * (sx**2 + sy**2) / 12.0,
                ]
            ),
        ),
        visuals=[
            yourdfpy.Visual(
                name="palm_visual",
                origin=below,
                geometry=palm_geom,
                material=yourdfpy.Material(
                    name="palm_color", color=yourdfpy.Color(rgba=np.array((0.3, 0.3, 0.3, 1.0)))
                ),
            )
        ],
        collisions=[yourdfpy.Collision(name="palm_collision", origin=below, geometry=palm_geom)],
    )
    links = [palm]
    joints = []
    if p.wrist:
        links.insert(0, yourdfpy.Link(name="base"))
        joints.append(
            yourdfpy.Joint(
                name="wrist",
                type="revolute",
                parent="base",
                child="palm",
                origin=_origin((0.0, 0.0, 0.0)),
                axis=np.array([1.0, 0.0, 0.0]),
                limit=yourdfpy.Limit(effort=p.effort, velocity=p.velocity, lower=-math.pi / 2, upper=math.pi / 2),
            )
        )
    grey = (0.8, 0.8, 0.8, 1.0)
    lengths = (p.l1, p.l2, p.l3, p.l4)
    names = finger_names(p.n_fingers)
    for k, f in enumerate(names):
        a = math.pi + 2.0 * math.pi * k / p.n_fingers
        base_xyz = (p.base_radius * math.cos(a), p.base_radius * math.sin(a), 0.0)
        yaw = math.remainder(a + math.pi, 2.0 * math.pi)
        if p.thumb:  # A at -x facing +x; the others side by side at +x facing -x
            a = math.pi if k == 0 else 0.0
            side = 0.0 if k == 0 else (k - 1 - (len(names) - 2) / 2.0) * p.finger_spacing
            base_xyz = (p.base_radius * math.cos(a), side, 0.0)
            yaw = 0.0 if k == 0 else math.pi
        parent = "palm"
        origins = [_origin(base_xyz, yaw)] + [_origin((0.0, 0.0, length)) for length in lengths[:3]]
        axes = [np.array([0.0, 0.0, 1.0])] + [np.array([0.0, 1.0, 0.0])] * 3
        if p.angle_decimals is not None:  # frames turned by ±round(π/2), axes x, y, x
            turn = math.floor(math.pi / 2.0 * 10**p.angle_decimals) / 10**p.angle_decimals  # 1.5707
            for j in (1, 2, 3):
                origins[j] = _origin((0.0, 0.0, lengths[j - 1]), turn if j % 2 else -turn, exact=True)
                axes[j] = np.array([1.0, 0.0, 0.0]) if j % 2 else np.array([0.0, 1.0, 0.0])
        for j in range(4):
            link = f"{f}_link{j + 1}"
            last = j == 3 and p.tip_on_joint
            links.append(_cylinder_link(link, max(lengths[j], 1e-3), p, grey))
            if last:  # the pad on link 4 itself: its frame sits on joint 4
                pad = _fingertip_link(link, p, at=p.l4)
                links[-1] = yourdfpy.Link(
                    name=link,
                    inertial=links[-1].inertial,
                    visuals=links[-1].visuals + pad.visuals,
                    collisions=links[-1].collisions + pad.collisions,
                )
            lo, hi = p.limits[j]
            axis = axes[j]
            if p.mirrored and j > 0:
                axis, lo, hi = -axis, -hi, -lo
            mimic = None
            if j == 3 and p.mimic_distal is not None:
                mimic = yourdfpy.Mimic(joint=f"{f}_joint3", multiplier=p.mimic_distal, offset=0.0)
            fixed = j == p.fixed_joint - 1 and p.finger_joints == 3
            joints.append(
                yourdfpy.Joint(
                    name=f"{f}_joint{j + 1}",
                    type="fixed" if fixed else "revolute",
                    parent=parent,
                    child=link,
                    origin=origins[j],
                    axis=None if fixed else axis,
                    limit=None if fixed else yourdfpy.Limit(effort=p.effort, velocity=p.velocity, lower=lo, upper=hi),
                    mimic=mimic,
                )
            )
            parent = link
        if p.tip_on_joint:
            continue
        contact = f"{f}_contact"
        links.append(_fingertip_link(contact, p))
        back = 0.0
        if p.angle_decimals is not None:
            back = -math.floor(math.pi / 2.0 * 10**p.angle_decimals) / 10**p.angle_decimals
        joints.append(
            yourdfpy.Joint(
                name=f"{f}_contact_joint",
                type="fixed",
                parent=parent,
                child=contact,
                origin=_origin((0.0, 0.0, p.l4), back, exact=p.angle_decimals is not None),
            )
        )
    return yourdfpy.Robot(name=p.name, links=links, joints=joints)


def _mimic_joints(robot: yourdfpy.Robot) -> list[yourdfpy.Joint]:
    """The joints of ``robot`` that carry a ``<mimic>``."""
    return [joint for joint in robot.joints if joint.mimic is not None]


def hand_urdf(params: HandParameters = PROTOTYPE) -> str:
    """The URDF text of the hand described by ``params``."""
    checks.instance("params", params, HandParameters, "graspopt.HandParameters")
    import yourdfpy
    from lxml import etree  # yourdfpy's own XML backend

    urdf = yourdfpy.URDF(robot=_robot(params), build_scene_graph=False, load_meshes=False)
    root = urdf.write_xml()
    if params.mimic_distal is not None:  # yourdfpy 0.0.5x parses <mimic> but does not write it
        for joint in _mimic_joints(urdf.robot):
            element = root.find(f"joint[@name='{joint.name}']")
            etree.SubElement(
                element,
                "mimic",
                attrib={
                    "joint": joint.mimic.joint,
                    "multiplier": repr(float(joint.mimic.multiplier)),
                    "offset": repr(float(joint.mimic.offset)),
                },
            )
    text = etree.tostring(root, pretty_print=True, xml_declaration=True, encoding="utf-8")
    return text.decode("utf-8")


def write_hand_urdf(path: str | os.PathLike[str], params: HandParameters = PROTOTYPE) -> Path:
    """Write the URDF of the hand described by ``params`` to ``path`` and return the path."""
    checks.instance("path", path, str | os.PathLike, "a file path (str or os.PathLike)")
    out = Path(path)
    out.write_text(hand_urdf(params))
    return out
