"""Hands written in MJCF (MuJoCo's XML), read through Pinocchio's MJCF parser.

:func:`graspopt.model.hand.load_hand` takes a ``.xml`` file (or text whose root element is
``<mujoco>``) as it takes a URDF: Pinocchio's ``buildModelFromMJCF`` (pin >= 3) builds the
kinematic tree, each ``<body>`` a link frame of its name, and everything after that is the URDF
path's (fingers from the leaf bodies or ``tips=``, ``lock=``, the tip radius, the pad normal).
The base is fixed: the bodies under ``<worldbody>`` hang on the world; a ``<freejoint>`` (or a
``type="free"`` joint) becomes Pinocchio's free-flyer, which the finger discovery refuses as it
refuses a floating URDF base, naming ``lock=``.

Checked here first, with :mod:`xml.etree.ElementTree`, and refused with a named
:class:`~graspopt.errors.HandModelError` (the limits are the URDF's, :mod:`graspopt.model.urdf_checks`):

- more than :data:`~graspopt.model.urdf_checks.MAX_URDF_BYTES`, ``<!ENTITY``, XML that is not
  well-formed, a root other than ``<mujoco>``;
- more than :data:`~graspopt.model.urdf_checks.MAX_LINKS` bodies or
  :data:`~graspopt.model.urdf_checks.MAX_JOINTS` joints; a body or joint without a name, two of
  one name; a joint ``axis`` that is not three finite numbers of norm at least
  :data:`~graspopt.model.urdf_checks.MIN_AXIS_NORM`; a ``pos``, ``quat``, ``euler``,
  ``axisangle``, ``xyaxes``, ``zaxis``, ``axis`` or ``range`` that is not its number of finite
  numbers (Pinocchio 4.1 reads ``pos="nan 0 0.1"`` as uninitialised memory, 2e243 m, without
  a word); after parsing, a placement that is not finite;
- what Pinocchio's MJCF parser does not read, or reads otherwise than MuJoCo: ``<include>``
  (it parses one file), ``<equality><joint>`` couplings (MuJoCo's mimic joints: Pinocchio drops
  them without a word), ``<frame>`` elements that hold bodies (Pinocchio 4.1 drops those
  bodies and their joints without a word), ``<attach>`` / ``<replicate>``, and a
  ``<compiler>`` that sets ``eulerseq`` or turns off ``autolimits``;
- a hinge or slide joint without finite limits is refused after parsing, as for URDFs.

The fingertip radius comes from the tip body's (or a body welded to it) sphere, capsule or
cylinder geoms, its ``size`` radius at its ``pos`` (``fromto``: the midpoint); geoms with
``contype="0" conaffinity="0"`` written on them (visual only) are skipped. Mesh files are not
opened (Pinocchio builds the model without them).
"""

from __future__ import annotations

import math
import os
import re
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..errors import HandModelError
from .urdf_checks import MAX_JOINTS, MAX_LINKS, MIN_AXIS_NORM, CollisionPrimitive, UrdfFacts, xml_root

__all__ = ["build_mjcf_model", "is_mjcf", "read_mjcf"]

#: Elements Pinocchio's MJCF parser does not read as MuJoCo does (module docstring), with the fix.
_UNREAD = {
    "include": "merge the included files into one (MuJoCo writes one: mujoco.MjSpec.from_file(path).to_xml())",
    "frame": "write the frame's pose into its bodies (Pinocchio drops the bodies inside a frame)",
    "attach": "write the attached model out (MuJoCo's spec.to_xml())",
    "replicate": "write the replicated bodies out (MuJoCo's spec.to_xml())",
}


#: Numeric attributes of the kinematic tree and how many numbers each takes (MuJoCo's XML reference).
_NUMBERS = {"pos": 3, "quat": 4, "euler": 3, "axisangle": 4, "xyaxes": 6, "zaxis": 3, "axis": 3, "range": 2}


def is_mjcf(xml: str) -> bool:
    """Whether the first element of ``xml`` is ``<mujoco>`` (the XML declaration and comments skipped)."""
    i = 0
    while True:
        i = xml.find("<", i)
        if i < 0:
            return False
        for opening, closing in (("<?", "?>"), ("<!--", "-->"), ("<!", ">")):
            if xml.startswith(opening, i):
                i = xml.find(closing, i + len(opening))
                if i < 0:
                    return False
                break
        else:
            return re.match(r"<mujoco[\s>/]", xml[i : i + 8]) is not None


def _floats(text: str | None, where: str, what: str) -> tuple[float, ...]:
    try:
        return tuple(float(x) for x in (text or "").split())
    except ValueError:
        raise HandModelError(f"{where}: {what} {text!r} is not a list of numbers") from None


def _primitives(body: ET.Element, where: str) -> tuple[CollisionPrimitive, ...]:
    name = body.get("name", "")
    out = []
    for geom in body.findall("geom"):
        kind = geom.get("type", "sphere")
        if kind not in ("sphere", "capsule", "cylinder"):
            continue
        if geom.get("contype") == "0" and geom.get("conaffinity") == "0":
            continue  # visual only
        size = _floats(geom.get("size"), where, f"body {name!r}: geom size")
        if not size or not np.isfinite(size[0]) or size[0] <= 0:
            continue  # the size comes from a default class or a fromto: not read
        fromto = _floats(geom.get("fromto"), where, f"body {name!r}: geom fromto")
        if len(fromto) == 6:
            centre = tuple(0.5 * (a + b) for a, b in zip(fromto[:3], fromto[3:], strict=True))
        else:
            pos = _floats(geom.get("pos"), where, f"body {name!r}: geom pos") or (0.0, 0.0, 0.0)
            centre = tuple(pos[:3]) if len(pos) >= 3 else (0.0, 0.0, 0.0)
        out.append(CollisionPrimitive(name, kind, float(size[0]), centre))  # type: ignore[arg-type]
    return tuple(out)


def read_mjcf(xml: str, where: str) -> UrdfFacts:
    """Check an MJCF's text before Pinocchio parses it (module docstring), and read its bodies.

    Returns:
        The :class:`~graspopt.model.urdf_checks.UrdfFacts` of the hand: bodies as links (file
        order), the bodies without child bodies as leaf links, no mimic couplings, the geoms'
        spheres, capsules and cylinders.

    Raises:
        HandModelError: one of the refusals of the module docstring, named.
    """
    root = xml_root(xml, where, "MJCF", "mujoco")
    for tag, fix in _UNREAD.items():
        found = root.findall(f".//{tag}")
        if tag == "frame":  # a frame that holds geoms or sites only moves no body: harmless
            found = [f for f in found if f.find(".//body") is not None or f.find(".//joint") is not None]
        if found:
            raise HandModelError(f"{where}: Pinocchio's MJCF parser does not read <{tag}> elements; {fix}")
    for compiler in root.iter("compiler"):
        if compiler.get("eulerseq") not in (None, "xyz"):
            raise HandModelError(
                f"{where}: <compiler eulerseq={compiler.get('eulerseq')!r}>: Pinocchio's MJCF parser reads Euler "
                "angles in the default order only; write orientations as quat= (MuJoCo's spec.to_xml() does)"
            )
        if compiler.get("autolimits") == "false":
            raise HandModelError(
                f'{where}: <compiler autolimits="false">: give every joint limited="true" and drop the '
                "attribute (Pinocchio's MJCF parser reads a range as a limit)"
            )
    couplings = root.findall("equality/joint")
    if couplings:
        pairs = ", ".join(f"{e.get('joint1')!r} -> {e.get('joint2')!r}" for e in couplings)
        raise HandModelError(
            f"{where}: the MJCF couples joints with <equality><joint> ({pairs}), which Pinocchio's MJCF parser "
            "drops; write the hand as a URDF with <mimic> joints, or lock the followers (lock=[...])"
        )
    world = root.find("worldbody")
    bodies = list(world.iter("body")) if world is not None else []
    joints = [j for b in bodies for j in b.findall("joint")]
    counts = ((len(bodies), "bodies", MAX_LINKS, "LINKS"), (len(joints), "joints", MAX_JOINTS, "JOINTS"))
    for count, kind, most, const in counts:
        if count > most:
            raise HandModelError(
                f"{where}: the MJCF has {count} {kind}; graspopt loads hands of at most {most} "
                f"(graspopt.model.urdf_checks.MAX_{const}): is this a hand?"
            )
    for kind, elements in (("body", bodies), ("joint", joints)):
        seen: set[str] = set()
        for k, e in enumerate(elements):
            name = e.get("name")
            if not name:
                raise HandModelError(
                    f"{where}: {kind} number {k + 1} (file order) has no name; graspopt names fingers, tips and "
                    f"joints after them: give every <body> and <joint> a name"
                )
            if name in seen:
                raise HandModelError(f"{where}: two {kind} elements are named {name!r}; rename one")
            seen.add(name)
    for element in world.iter() if world is not None else ():
        for attr, count in _NUMBERS.items():
            text = element.get(attr)
            if text is None:
                continue
            what = f"<{element.tag} name={element.get('name')!r}> {attr}"
            values = _floats(text, where, what)
            if attr in ("quat", "axis") and len(values) == count and math.hypot(*values) < MIN_AXIS_NORM:
                raise HandModelError(f"{where}: {what}={text!r}: expected a direction (norm >= {MIN_AXIS_NORM:g})")
            if len(values) != count or not all(math.isfinite(v) for v in values):
                raise HandModelError(
                    f"{where}: {what}={text!r}: expected {count} finite numbers (Pinocchio's MJCF parser reads "
                    "anything else as garbage without a word)"
                )
    names = [b.get("name", "") for b in bodies]
    leaves = [b.get("name", "") for b in bodies if b.find("body") is None and b.get("name")]
    return UrdfFacts(
        links=tuple(names),
        leaf_links=tuple(leaves),
        joint_limits={},
        mimics={},
        primitives={b.get("name", ""): _primitives(b, where) for b in bodies if b.get("name")},
    )


def build_mjcf_model(xml: str, where: str, path: Path | None = None) -> tuple[pin.Model, UrdfFacts]:
    """Pinocchio's model of an MJCF hand (fixed base) and the facts :func:`read_mjcf` reads.

    Args:
        xml: The MJCF text.
        where: The file name or ``"<MJCF string>"``, for messages.
        path: The file, when there is one (Pinocchio's parser reads files only; text is written
            to a private temporary file first).

    Raises:
        HandModelError: a refusal of :func:`read_mjcf`, or Pinocchio cannot parse the file.
    """
    facts = read_mjcf(xml, where)
    try:
        if path is not None:
            model = pin.buildModelFromMJCF(str(path))
        else:
            with tempfile.TemporaryDirectory(prefix="graspopt-mjcf-") as tmp:
                file = os.path.join(tmp, "hand.xml")
                with open(file, "w", encoding="utf-8") as fh:
                    fh.write(xml)
                model = pin.buildModelFromMJCF(file)
    except (RuntimeError, ValueError, IndexError, KeyError) as exc:  # IndexError: an unknown class name
        lines = [line for line in str(exc).strip().splitlines() if line.strip()]
        detail = lines[-1].strip() if lines else type(exc).__name__  # Pinocchio's "message:" comes last
        raise HandModelError(f"{where}: Pinocchio cannot parse the MJCF: {detail[:300]}") from exc
    for j in range(1, model.njoints):
        if not np.all(np.isfinite(model.jointPlacements[j].homogeneous)):
            raise HandModelError(
                f"{where}: the placement of joint {model.names[j]!r} is not finite (a NaN or inf in its body's "
                "pos/quat/euler); write finite numbers"
            )
    for frame in model.frames:
        if not np.all(np.isfinite(frame.placement.homogeneous)):
            raise HandModelError(
                f"{where}: the placement of {frame.name!r} is not finite (a NaN or inf in its pos/quat/euler); "
                "write finite numbers"
            )
    return model, facts
