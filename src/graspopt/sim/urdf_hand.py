"""The MuJoCo model of a hand loaded from its own URDF file (the Allegro), holding an object.

:func:`graspopt.sim.model.build_model` builds *generated* hands from their parameters; this
module builds any hand that :func:`graspopt.model.hand.load_hand` read from a URDF file, from
that same file, so MuJoCo and the planner's Pinocchio model share the kinematic tree (link
placements, joint axes and limits, inertias). What MuJoCo's URDF importer is given, and what
is changed after it, with ``MjSpec``:

- **Visual meshes are dropped** before MuJoCo sees the file (``<visual>`` elements removed:
  the Allegro's are ``package://`` STL files, which only draw), and static links are not fused
  (``fusestatic="false"``), so each tip link stays a body of its own, named as in the URDF.
  Inertias that break the triangle inequality (the Allegro's ``link_1.0`` …: MuJoCo refuses
  them, "A + B >= C") are balanced by MuJoCo's ``balanceinertia`` (the smallest change that
  makes them physical); masses and centres of mass stay the URDF's.
- **Collision geometry is simplified**: no geom of the URDF collides (``contype =
  conaffinity = 0``). Only pad–object pairs do (explicit ``<pair>`` elements, condim
  :attr:`~graspopt.sim.model.SimSettings.condim`, the material's parameters from
  :func:`graspopt.sim.contact.contact_parameters`), as in the generated hands' model. So a
  finger link passing through the object, or fingers through each other, is not seen.
- **Pads as graspopt models them.** The planner's contact point of a finger is the origin of
  its contact frame c, its pad normal n = s a × d (:meth:`~graspopt.model.hand.Hand.pad_normal`),
  and equilibrium puts the force through c (within the clearance box). On the Allegro c is the
  centre of the URDF's 12 mm tip sphere; the pad here is a capsule of the finger's
  ``tip_radius`` R whose surface passes through c with outward normal n: centred at
  ``c − R n``, its axis along the distal direction d, ``pad_below`` / ``pad_above`` of straight
  part about c — the generated hands' pad (:mod:`graspopt.sim.model`). It stands R behind
  the URDF's sphere, so that the point the model reasons about is where MuJoCo touches.
- **Joint friction and damping** of the URDF (``<dynamics>``; the Allegro's 3–10 N m s/rad
  and 5–12 N m of Coulomb friction, which would hold a servo of 100 N m/rad more than 0.05 rad
  off its command) are set to zero, as the planner's model has none; each joint gets the
  servo armature of :class:`~graspopt.sim.model.SimSettings`.
- **Servos**: one position actuator per joint of ``q`` (``kp``, critically damped ``kv``),
  torque limited to the URDF's effort, as for generated hands.
- **Base**: fixed (the URDF's root is the world, z up, as everywhere in graspopt); the object is
  a free body (sphere or box) at ``obj.com`` with ``settings.object_mass``.

The returned :class:`~graspopt.sim.model.SimModel` runs in :class:`graspopt.sim.run.Simulation`
like a generated hand's; its ``params`` is None.

:func:`squeezed_contacts` is the squeeze of :func:`graspopt.sim.run.squeezed` for fingers the
closed form does not solve (the Allegro thumb): each contact is pushed along its pad normal by
damped least squares on the finger's joints.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping

import numpy as np

from ..contact.materials import Material, SoftContact, resolve_contact
from ..errors import InvalidInput, UnreachableTarget
from ..model.hand import Hand
from ..model.objects import Cube, GraspedObject, Sphere
from ._mujoco import require_mujoco
from .model import SimModel, SimSettings, add_object, add_pad, add_pairs, add_servo, configure_spec, finish_model

__all__ = ["build_hand_model", "squeezed_contacts"]

#: Contact position error at which the squeeze stops [m] (1 nm; contacts move by millimetres).
_SQUEEZE_TOLERANCE = 1e-9


def _urdf_for_mujoco(text: str) -> str:
    """The URDF without ``<visual>`` elements, with MuJoCo's compiler told to keep static links."""
    root = ET.fromstring(text)
    if root.tag != "robot":
        raise InvalidInput(f"hand URDF: expected a <robot> root element, got <{root.tag}>")
    for link in root.iter("link"):
        for visual in link.findall("visual"):
            link.remove(visual)
    for old in root.findall("mujoco"):
        root.remove(old)
    extra = ET.SubElement(root, "mujoco")
    ET.SubElement(extra, "compiler", fusestatic="false", discardvisual="false", balanceinertia="true")
    return ET.tostring(root, encoding="unicode")


def _quat_z_to(v: np.ndarray) -> list[float]:
    """A wxyz quaternion turning the z axis onto the unit vector ``v``."""
    z = np.array([0.0, 0.0, 1.0])
    c = float(z @ v)
    axis = np.cross(z, v)
    s = float(np.linalg.norm(axis))
    if s < 1e-12:
        return [1.0, 0.0, 0.0, 0.0] if c > 0 else [0.0, 1.0, 0.0, 0.0]
    half = 0.5 * math.atan2(s, c)
    a = axis / s
    return [math.cos(half), *(math.sin(half) * a).tolist()]


def _check_hand(hand: Hand) -> None:
    if not isinstance(hand, Hand):
        raise InvalidInput(f"hand: expected a Hand (graspopt.load_hand), got {type(hand).__name__}")
    if hand.urdf is None or hand.urdf.suffix.lower() != ".urdf":
        raise InvalidInput(
            f"hand: the simulation builds a hand from its URDF file, {hand!r} has none "
            "(load it from a .urdf path or a built-in name; generated hands: sim.build_model)"
        )
    if hand.locked:
        raise InvalidInput(
            f"hand: locked joints ({', '.join(hand.locked)}) are not simulated; load the hand without lock="
        )
    if any(f.mimic_joint_names for f in hand.fingers):
        raise InvalidInput("hand: mimic joints are not simulated; give a hand without <mimic> joints")
    if hand.model.nq != hand.model.nv:
        raise InvalidInput(
            f"hand: expected one coordinate per joint (nq = nv), got nq {hand.model.nq}, nv {hand.model.nv}"
        )


def build_hand_model(
    hand: Hand,
    obj: GraspedObject,
    material: str | Material | SoftContact,
    settings: SimSettings | None = None,
) -> SimModel:
    """Build the MuJoCo model of a URDF hand holding ``obj`` (module docstring).

    Args:
        hand: A hand loaded from a URDF file (``load_hand("allegro-right")``), without
            ``lock`` and without mimic joints; every contact frame a link of the URDF.
        obj: A :class:`~graspopt.model.objects.Sphere` or :class:`~graspopt.model.objects.Cube`,
            its ``com`` the start of the free body, world frame [m].
        material: The fingertip material (name or Material: the Hertz contact at each finger's
            ``tip_radius``; or a resolved SoftContact, used as it is).
        settings: Simulation settings (default :class:`~graspopt.sim.model.SimSettings`);
            only the capsule pad is built (``pad="capsule"``).

    Returns:
        The :class:`~graspopt.sim.model.SimModel` (``params`` None, ``joint_names`` the hand's).

    Raises:
        MissingDependency: MuJoCo is not installed.
        InvalidInput: a hand without a URDF file, with locked or mimic joints, a contact frame
            that is no link of the URDF; another pad variant; another object kind; MuJoCo's
            compiler refusing the scene.
    """
    mujoco = require_mujoco()
    _check_hand(hand)
    s = SimSettings() if settings is None else settings
    if s.pad != "capsule":
        raise InvalidInput(f"settings.pad: a URDF hand gets the capsule pad only, got {s.pad!r} (use pad='capsule')")
    if not isinstance(obj, Sphere | Cube):
        raise InvalidInput(f"obj: expected a Sphere or a Cube, got {obj!r}")
    spec = mujoco.MjSpec.from_string(_urdf_for_mujoco(hand.urdf.read_text()))
    configure_spec(spec, s)
    bodies = {b.name for b in spec.bodies}
    q_ref = hand.neutral()
    fingers = tuple(f.name for f in hand.fingers)
    contacts_soft: dict[str, SoftContact] = {}
    for f in hand.fingers:
        if f.contact_frame not in bodies:
            raise InvalidInput(
                f"hand: finger {f.name!r} has its contact frame {f.contact_frame!r}, which is no link of the URDF "
                "(a tip given as a link plus an offset is not simulated); give tips= as link names"
            )
        contacts_soft[f.name] = (
            material
            if isinstance(material, SoftContact)
            else resolve_contact(material, fingertip_radius=f.tip_radius, grip_force=s.grip_force)
        )
        _, d, n = hand.tip_geometry(q_ref, [f.name])[f.name]
        R = hand.frame_placement(f.contact_frame, q_ref).rotation
        d_loc, n_loc = R.T @ d, R.T @ n  # constant in the tip link: both are fixed to the distal joint
        r = f.tip_radius
        half = (s.pad_below + s.pad_above) / 2.0
        body = spec.body(f.contact_frame)
        pos = (-r * n_loc + 0.5 * (s.pad_above - s.pad_below) * d_loc).tolist()
        add_pad(body, body, f.name, r, half, pos, quat=_quat_z_to(d_loc))
    limits = {j.name: j for j in spec.joints}
    pm = hand.model
    effort = {jn: float(pm.effortLimit[pm.joints[pm.getJointId(jn)].idx_v]) for jn in hand.joint_names}
    for jn in hand.joint_names:
        joint = limits[jn]
        joint.armature = s.armature
        joint.damping = np.zeros(3)  # MuJoCo 3.3+: one entry per degree of freedom of the joint
        joint.frictionloss = 0.0
        add_servo(spec, joint, s, effort[jn])
    add_object(spec, obj, s)
    add_pairs(spec, fingers, s.condim)
    try:
        model = spec.compile()
    except ValueError as exc:
        detail = str(exc).splitlines()[0].removeprefix("Error: ").strip()
        raise InvalidInput(f"MuJoCo cannot compile {hand!r} holding {obj.label}: {detail}") from None
    return finish_model(model, spec, None, obj, contacts_soft, s, tuple(hand.joint_names))


def squeezed_contacts(hand: Hand, q: object, depths: Mapping[str, float], iterations: int = 50) -> np.ndarray:
    """``q`` with each finger's contact pushed ``depths[f]`` [m] along its pad normal at ``q``.

    Damped least squares on the finger's own joints (the smallest joint change that reaches
    the target; the pad turns a little with it, unlike :func:`graspopt.sim.run.squeezed`,
    which keeps the distal angle with the closed form), inside the joint limits.

    Raises:
        UnreachableTarget: a target not reached to 1 nm (out of reach, or against a limit).
    """
    qq = hand.check_q(q).copy()
    for name, depth in depths.items():
        f = hand.finger(name)
        idx = list(f.q_indices)
        c0, _, n0 = hand.tip_geometry(qq, [f.name])[f.name]
        target = c0 + float(depth) * n0
        for _ in range(iterations):
            err = target - hand.contact_points(qq)[f.name]
            if float(np.linalg.norm(err)) < _SQUEEZE_TOLERANCE:
                break
            J = hand.contact_jacobian(f, qq)[:, idx]
            step = J.T @ np.linalg.solve(J @ J.T + 1e-9 * np.eye(3), err)
            qq[idx] = np.clip(qq[idx] + step, hand.lower[idx], hand.upper[idx])
        miss = float(np.linalg.norm(target - hand.contact_points(qq)[f.name]))
        if miss >= _SQUEEZE_TOLERANCE:
            raise UnreachableTarget(
                f.name,
                target,
                miss,
                f"squeezed {1e3 * float(depth):.3f} mm along the pad normal: a joint limit or the edge of reach; "
                "give a smaller squeeze or another grasp",
            )
    return qq
