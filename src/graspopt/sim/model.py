"""The MuJoCo model of a generated hand holding an object, from the hand's own URDF.

One source of truth: the hand is :func:`graspopt.model.generator.hand_urdf` of its
:class:`~graspopt.model.generator.HandParameters`, compiled by MuJoCo's URDF importer (links, joint
axes, limits, inertias and efforts as the planner's Pinocchio model sees them), then edited
with ``MjSpec``:

- **Servos**: one position actuator per joint (``kp``, critically damped ``kv``), torque
  limited to the URDF's effort, joint armature standing for a geared DC motor.
- **Pads**: the URDF draws each fingertip as a sphere of ``fingertip_radius`` whose surface
  passes through the contact point. The paper's pads are semi-cylinders along the distal
  link (Fig. 6: "the fingertip surface was designed as a cylindrical curve"), so the
  simulation replaces that sphere by a capsule of the same radius, centred on the same
  point, with its axis along L4 (±10 mm about the contact point): across the link it is
  as round as the sphere (it slides sideways when θ1 turns), in the finger plane its normal is perpendicular to L4 — the
  model's pad normal, which tilts with the distal link (Fig. 7, 9).
- **Contacts**: only pad–object pairs collide (explicit ``<pair>`` elements, every other
  geom has ``contype = conaffinity = 0``): the URDF's link cylinders are drawn on the
  kinematic axis and would poke 8 mm through the pad's contact point into the object.
  Each pair gets the material's parameters from :func:`graspopt.sim.contact.contact_parameters`
  (soft contact, elliptic cone, condim 6).
- **Object**: a free body (sphere or box) at the grasp's centre of mass, with a mass
  (default :data:`graspopt.contact.materials.DEFAULT_OBJECT_MASS`, the solid PLA 70 mm sphere; the
  cube gets the same mass, i.e. a printed cube at ≈ 52 % infill, so that both are held by
  the same grip force).
- Gravity −9.81 m/s² along world z (MuJoCo's default), implicit-fast integrator.

World frame = the URDF's root (the palm), z up, as everywhere in graspopt.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Any

import numpy as np

from ..contact.materials import DEFAULT_OBJECT_MASS, Material, SoftContact, resolve_contact
from ..errors import InvalidInput
from ..model.generator import PROTOTYPE, HandParameters, finger_names, hand_urdf
from ..model.hand import Hand
from ..model.objects import Cube, GraspedObject, Sphere
from ._mujoco import require_mujoco
from .clearance_pad import PAD_VARIANTS, pad_holder
from .contact import DEFAULT_IMPRATIO, DEFAULT_TIMESTEP, MujocoContact, contact_parameters

__all__ = ["CONDIMS", "SimModel", "SimSettings", "build_model", "hand_parameters"]

#: The contact dimensionalities :attr:`SimSettings.condim` takes (MuJoCo: 1 is frictionless).
CONDIMS = (3, 4, 6)


@dataclass(frozen=True)
class SimSettings:
    """Settings of the simulated hand that the URDF does not carry.

    Attributes:
        timestep: Simulation timestep [s].
        kp: Position-servo stiffness of every joint [N m/rad]. 100 N m/rad puts the pad's
            Cartesian servo stiffness (≈ kp / L², L ≈ 0.08 m) an order above the softest
            contact's (≈ 1000 N/m), so the commanded squeeze mostly goes into the contact.
        armature: Joint armature [kg m²]: a geared DC motor's reflected rotor inertia, rotor
            ≈ 1e-7 kg m² × gear ratio² (100²) — the paper's "8 DC geared motors" (sec. IV-B).
        impratio: MuJoCo's frictional / normal impedance ratio (elliptic cones).
        pad_below: Length of the capsule pad's straight part below the contact point, along
            L4 [m] (our choice: the pad covers ±10 mm about the contact point).
        pad_above: Its length above the contact point [m] (the φ experiment, where the
            contact rolls up the pad, lengthens it).
        object_mass: Mass of the object [kg].
        grip_force: Design grip force per fingertip [N] for the Hertz stiffness and the
            squeeze; None: :data:`graspopt.contact.materials.DEFAULT_GRIP_FORCE`.
        pad: How the pad hangs on the distal link, one of
            :data:`graspopt.sim.clearance_pad.PAD_VARIANTS`: ``"capsule"`` welded (default),
            ``"slide"`` on two tangential slides limited to ±r (the paper's spherical joint with
            clearance, translational reading: the variant that reproduces the 16-line test),
            ``"ball"`` a spherical pad on a ball joint of range r/R at its centre (the angular
            reading, which does not); sim.clearance_pad gives the measurements and why.
        condim: MuJoCo contact dimensionality of every pad–object pair: 6 (sliding, torsional
            and rolling friction, :mod:`graspopt.sim.contact`; the default), 4 (sliding and
            torsional) or 3 (sliding only: point contacts with Coulomb friction, the n-finger
            model's contacts). For studies of what the extra moments carry.
    """

    timestep: float = DEFAULT_TIMESTEP
    kp: float = 100.0
    armature: float = 1e-3
    impratio: float = DEFAULT_IMPRATIO
    pad_below: float = 0.010
    pad_above: float = 0.010
    object_mass: float = DEFAULT_OBJECT_MASS
    grip_force: float | None = None
    pad: str = "capsule"
    condim: int = 6

    def __post_init__(self) -> None:
        if self.pad not in PAD_VARIANTS:
            raise InvalidInput(f"pad: expected one of {', '.join(PAD_VARIANTS)}, got {self.pad!r}")
        if isinstance(self.condim, bool) or self.condim not in CONDIMS:
            raise InvalidInput(f"condim: expected one of {', '.join(map(str, CONDIMS))}, got {self.condim!r}")
        for key in ("timestep", "kp", "armature", "impratio", "pad_below", "pad_above", "object_mass"):
            value = getattr(self, key)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise InvalidInput(f"{key}: expected a finite value > 0, got {value!r}")
        if self.grip_force is not None and not (math.isfinite(self.grip_force) and self.grip_force > 0):
            raise InvalidInput(f"grip_force: expected a finite value > 0 N or None, got {self.grip_force!r}")

    @property
    def kv(self) -> float:
        """Servo damping [N m s/rad]: critical for the armature, ``2 √(kp · armature)``."""
        return 2.0 * math.sqrt(self.kp * self.armature)


@dataclass(frozen=True, eq=False)
class SimModel:
    """A compiled MuJoCo model of a hand holding an object, with its index maps.

    Attributes:
        model: The ``mujoco.MjModel``.
        params: The hand's parameters (the URDF it was built from), or None for a hand
            built from a URDF file (:func:`graspopt.sim.urdf_hand.build_hand_model`).
        obj: The object, its ``com`` where the body starts [m].
        material: The fingertip material's name.
        contacts: Finger -> MuJoCo contact parameters of its pad–object pair.
        settings: The simulation settings.
        joint_names: The hand's joints in Pinocchio order (the planner's ``q`` order).
        qpos_adr: ``qpos`` address of each joint, in ``joint_names`` order.
        dof_adr: ``qvel`` address of each joint, in ``joint_names`` order.
        actuators: Actuator id of each joint, in ``joint_names`` order.
        fingers: The fingers' names.
        pad_geoms: Finger -> geom id of its pad.
        contact_sites: Finger -> site id of its contact point (the URDF's contact frame).
        object_body: Body id of the object.
        object_geom: Geom id of the object.
        object_qpos_adr: ``qpos`` address of the object's free joint (position, then wxyz quaternion).
        object_dof_adr: ``qvel`` address of the object's free joint.
    """

    model: Any
    params: HandParameters
    obj: GraspedObject
    material: str
    contacts: Mapping[str, MujocoContact]
    settings: SimSettings
    joint_names: tuple[str, ...]
    qpos_adr: np.ndarray
    dof_adr: np.ndarray
    actuators: np.ndarray
    fingers: tuple[str, ...]
    pad_geoms: Mapping[str, int]
    contact_sites: Mapping[str, int]
    object_body: int
    object_geom: int
    object_qpos_adr: int
    object_dof_adr: int
    _spec: Any = field(default=None, repr=False)

    def data(self) -> Any:
        """A fresh ``mujoco.MjData`` of the model."""
        return require_mujoco().MjData(self.model)


def hand_parameters(hand: Hand) -> HandParameters:
    """The parameters of a generated hand, the ones its MuJoCo model is built from.

    Raises:
        InvalidInput: the hand was not generated (e.g. the Allegro hand, a URDF file other
            than the shipped prototype, a hand loaded with ``tips`` or ``lock``), or is one of
            the generator's structural variants: the simulation builds the hand from its
            parameters, with the paper's four-joint fingers and contact links.
    """
    p = hand.params
    if p is None:
        raise InvalidInput(
            f"hand: the simulation needs a generated hand ('prototype' or load_hand(HandParameters(...))), got {hand!r}"
        )
    variants = {
        "wrist": p.wrist,
        "mimic_distal": p.mimic_distal is not None,
        "finger_joints": p.finger_joints != 4,
        "thumb": p.thumb,
        "tip_on_joint": p.tip_on_joint,
        "angle_decimals": p.angle_decimals is not None,
        "mirrored": p.mirrored,
    }
    odd = [k for k, v in variants.items() if v]
    if odd:
        raise InvalidInput(
            f"hand: the simulation builds the paper-structured generated hands, not the {', '.join(odd)} variant "
            "(HandParameters with those left at their defaults)"
        )
    return p


def _pinocchio_joint_order(params: HandParameters) -> tuple[str, ...]:
    """The planner's joint order for a generated hand: finger by finger, joints 1..4."""
    return tuple(f"{f}_joint{j}" for f in finger_names(params.n_fingers) for j in range(1, 5))


def build_model(
    obj: GraspedObject,
    material: str | Material | SoftContact,
    params: HandParameters = PROTOTYPE,
    settings: SimSettings | None = None,
) -> SimModel:
    """Build the MuJoCo model of the hand ``params`` holding ``obj`` (module docstring).

    Args:
        obj: A :class:`~graspopt.model.objects.Sphere` or :class:`~graspopt.model.objects.Cube`, its
            ``com`` the start position of the free body, world frame [m].
        material: The fingertip material (name, Material or a Hertz SoftContact).
        params: The hand's parameters (default: the prototype).
        settings: Simulation settings (default :class:`SimSettings`).

    Returns:
        The :class:`SimModel`.

    Raises:
        MissingDependency: MuJoCo is not installed.
        InvalidInput: An object of another kind; a material without a Young's modulus.
        UnknownMaterial: An unknown material name.
    """
    mujoco = require_mujoco()
    s = SimSettings() if settings is None else settings
    if not isinstance(obj, Sphere | Cube):
        raise InvalidInput(f"obj: expected a Sphere or a Cube, got {obj!r}")
    contact = resolve_contact(material, grip_force=s.grip_force) if not isinstance(material, SoftContact) else material
    name = params.name
    urdf = hand_urdf(params)
    # Keep the fixed contact links as bodies (they carry the pads and the contact sites).
    marker = f'<robot name="{name}">'
    if marker not in urdf:  # pragma: no cover - hand_urdf always writes this element
        raise InvalidInput(f"hand URDF: expected a <robot name={name!r}> element")
    urdf = urdf.replace(marker, marker + '<mujoco><compiler fusestatic="false" discardvisual="true"/></mujoco>', 1)
    spec = mujoco.MjSpec.from_string(urdf)
    # Every geom below gets contype = conaffinity = 0 (only explicit pairs collide), which
    # MuJoCo's discardvisual would take for visual-only geoms and drop: keep them all.
    spec.compiler.discardvisual = False
    configure_spec(spec, s)
    fingers = tuple(finger_names(params.n_fingers))
    r = params.fingertip_radius
    for f in fingers:
        body = spec.body(f"{f}_contact")
        for g in list(body.geoms):
            spec.delete(g)
        # On the URDF sphere's centre (its surface passes through the contact), along L4 (z);
        # on the contact body itself, or on a clearance joint (sim.clearance_pad).
        half = (s.pad_below + s.pad_above) / 2.0
        centre = [-r, 0.0, (s.pad_above - s.pad_below) / 2.0]
        holder, pos, capsule = pad_holder(body, f, s.pad, contact, r, centre, half)
        add_pad(holder, body, f, r, half, pos, capsule=capsule)
    joint_names = _pinocchio_joint_order(params)
    for jn in joint_names:
        joint = spec.joint(jn)
        joint.armature = s.armature
        add_servo(spec, joint, s, params.effort)
    add_object(spec, obj, s)
    add_pairs(spec, fingers, s.condim)
    light = spec.worldbody.add_light()
    light.pos = [0.0, -0.4, 0.5]
    light.dir = [0.0, 0.6, -0.8]
    cam = spec.worldbody.add_camera()
    cam.name = "front"  # looks along +y at the finger plane (world XZ), z up in the image
    cam.pos = [0.0, -0.30, float(obj.com[2]) - 0.035]
    cam.alt.type = mujoco.mjtOrientation.mjORIENTATION_XYAXES
    cam.alt.xyaxes = [1.0, 0.0, 0.0, 0.0, 0.0, 1.0]
    try:
        model = spec.compile()
    except ValueError as exc:  # MuJoCo's compiler refuses the scene, e.g. a near-zero inertia
        detail = str(exc).splitlines()[0].removeprefix("Error: ").strip()
        raise InvalidInput(
            f"MuJoCo cannot simulate {obj.label} with a {s.object_mass:.4g} kg mass: {detail}; give a larger object"
        ) from None

    return finish_model(model, spec, params, obj, dict.fromkeys(fingers, contact), s, joint_names)


def configure_spec(spec: Any, s: SimSettings) -> None:
    """Timestep, implicit-fast integrator, elliptic cones, impratio; no geom of the hand collides."""
    mujoco = require_mujoco()
    spec.option.timestep = s.timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = s.impratio
    for g in spec.geoms:
        g.contype = 0
        g.conaffinity = 0


def add_pad(
    holder: Any,
    body: Any,
    finger: str,
    radius: float,
    half: float,
    pos: list[float],
    *,
    capsule: bool = True,
    quat: list[float] | None = None,
) -> None:
    """Finger ``finger``'s pad geom on ``holder`` and its contact site on ``body``.

    The pad is a capsule of ``radius`` and half-length ``half`` [m] (a sphere when ``capsule`` is
    False) at ``pos`` (and ``quat``) in the holder's frame. It collides with nothing by itself:
    :func:`add_pairs` names it in explicit contact pairs.
    """
    mujoco = require_mujoco()
    pad = holder.add_geom()
    pad.name = f"{finger}_pad"
    pad.type = mujoco.mjtGeom.mjGEOM_CAPSULE if capsule else mujoco.mjtGeom.mjGEOM_SPHERE
    pad.size = [radius, half, 0.0]
    pad.pos = pos
    if quat is not None:
        pad.quat = quat
    pad.contype = 0
    pad.conaffinity = 0
    pad.rgba = [0.2, 0.6, 0.9, 1.0]
    site = body.add_site()
    site.name = f"{finger}_contact_site"
    site.size = [0.002, 0.0, 0.0]


def add_servo(spec: Any, joint: Any, s: SimSettings, effort: float) -> None:
    """A position actuator on ``joint`` (kp, kv of ``s``), within its range, torque within ±effort [N m]."""
    mujoco = require_mujoco()
    act = spec.add_actuator()
    act.name = joint.name
    act.target = joint.name
    act.trntype = mujoco.mjtTrn.mjTRN_JOINT
    act.set_to_position(kp=s.kp, kv=s.kv)
    act.ctrlrange = list(joint.range)
    act.ctrllimited = True
    act.forcerange = [-effort, effort]
    act.forcelimited = True


def add_object(spec: Any, obj: GraspedObject, s: SimSettings) -> None:
    """The object: a free body ``"object"`` at ``obj.com`` with geom ``"object_geom"`` of ``s.object_mass``."""
    mujoco = require_mujoco()
    body = spec.worldbody.add_body()
    body.name = "object"
    body.pos = [float(x) for x in obj.com]
    body.add_freejoint()
    geom = body.add_geom()
    geom.name = "object_geom"
    geom.contype = 0
    geom.conaffinity = 0
    geom.rgba = [0.95, 0.55, 0.2, 1.0]
    if isinstance(obj, Sphere):
        geom.type = mujoco.mjtGeom.mjGEOM_SPHERE
        geom.size = [obj.diameter / 2.0, 0.0, 0.0]
    else:
        geom.type = mujoco.mjtGeom.mjGEOM_BOX
        geom.size = [obj.size / 2.0] * 3
    geom.mass = s.object_mass
    # Orientation markers for pictures (sites: no mass, no contact): the object's x and z axes.
    half = obj.half_width
    for axis, quat in (("x", [0.7071068, 0.0, 0.7071068, 0.0]), ("z", [1.0, 0.0, 0.0, 0.0])):
        mark = body.add_site()
        mark.name = f"object_{axis}_marker"
        mark.type = mujoco.mjtGeom.mjGEOM_CAPSULE
        mark.size = [0.08 * half, 1.25 * half, 0.0]  # pokes out of the object
        mark.quat = quat
        mark.rgba = [0.15, 0.15, 0.15, 1.0] if axis == "x" else [0.9, 0.9, 0.9, 1.0]


def add_pairs(spec: Any, fingers: tuple[str, ...], condim: int) -> None:
    """One contact pair ``"{f}_pad_object"`` per finger: its pad ``"{f}_pad"`` and the object."""
    for f in fingers:
        pair = spec.add_pair()
        pair.name = f"{f}_pad_object"
        pair.geomname1 = f"{f}_pad"
        pair.geomname2 = "object_geom"
        pair.condim = condim


def finish_model(
    model: Any,
    spec: Any,
    params: HandParameters | None,
    obj: GraspedObject,
    contacts_by_finger: Mapping[str, SoftContact],
    s: SimSettings,
    joint_names: tuple[str, ...],
) -> SimModel:
    """The :class:`SimModel` of a compiled scene: each pad pair gets its material's parameters."""
    fingers = tuple(contacts_by_finger)
    obj_id = model.body("object").id
    contacts = {}
    for f, contact in contacts_by_finger.items():
        pad_body = int(model.geom_bodyid[model.geom(f"{f}_pad").id])  # the contact body, or the clearance pad's
        a_hat = float(model.body_invweight0[obj_id, 0] + model.body_invweight0[pad_body, 0])
        # A capsule pad parallel to a box face touches it along a line: 2 points.
        c = contact_parameters(contact, a_hat, timestep=s.timestep, points=1 if isinstance(obj, Sphere) else 2)
        c = replace(c, condim=s.condim)
        pid = model.pair(f"{f}_pad_object").id
        model.pair_dim[pid] = s.condim
        model.pair_friction[pid] = c.friction
        model.pair_solref[pid] = c.solref
        model.pair_solimp[pid] = c.solimp
        model.pair_solreffriction[pid] = c.solreffriction
        contacts[f] = c
    obj_joint = model.body_jntadr[obj_id]
    return SimModel(
        model=model,
        params=params,
        obj=obj,
        material=next(iter(contacts_by_finger.values())).material.name,
        contacts=MappingProxyType(contacts),
        settings=s,
        joint_names=joint_names,
        qpos_adr=np.array([model.joint(j).qposadr[0] for j in joint_names]),
        dof_adr=np.array([model.joint(j).dofadr[0] for j in joint_names]),
        actuators=np.array([model.actuator(j).id for j in joint_names]),
        fingers=fingers,
        pad_geoms=MappingProxyType({f: model.geom(f"{f}_pad").id for f in fingers}),
        contact_sites=MappingProxyType({f: model.site(f"{f}_contact_site").id for f in fingers}),
        object_body=obj_id,
        object_geom=model.geom("object_geom").id,
        object_qpos_adr=int(model.jnt_qposadr[obj_joint]),
        object_dof_adr=int(model.jnt_dofadr[obj_joint]),
        _spec=spec,
    )
