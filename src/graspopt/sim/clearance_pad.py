"""The paper's fingertip in MuJoCo: a pad on a joint with clearance (sec. II), beside the capsule pad.

The paper models a soft fingertip as a *spherical joint with clearance* (Fig. 2): the contact
may be anywhere within the clearance radius r of the nominal contact point c, so the force
line may pass anywhere within r of c; the 16-line test asks whether some line through both
clearance regions lies in both friction cones. r is the material's Hertz contact radius at
the grip force (:func:`graspopt.contact.materials.hertz_contact_radius`). Two physical
readings of "a ball joint whose range is the clearance", selected by
:attr:`graspopt.sim.model.SimSettings.pad` (``build_model`` calls :func:`pad_holder` and puts
the capsule pad geom on the body it returns; nothing else of the model changes):

- ``"capsule"`` (default): no joint; the capsule is welded to the distal link (sim.model).
- ``"slide"`` — the translational reading, as the joint-clearance literature has it: the ball
  (the pad) translates in its socket (the distal link) by up to r. The pad body sits at the
  contact point, on two slide joints along the pad's tangents t1, t2 (the contact frame's y
  and z), each limited to ±r: the pad's reachable contact points are the square
  ``c ± r t1 ± r t2`` whose corners are exactly the 16-line test's interval points
  (:func:`graspopt.contact.frames.interval_points`). No slide along the normal: the normal
  compliance is the contact's own (sim.contact, Hertz's secant stiffness), and a third slide
  would count it twice. Springs: Mindlin's tangential stiffness of a Hertzian patch,
  ``k_t = 8 a G*`` with ``G* = G/(2 − ν)``, ``G = E/(2(1 + ν))`` (Johnson, *Contact
  Mechanics*, 1985, §7.2, an elastic sphere on a rigid flat), at the same grip force as a;
  critically damped for the pad's mass.
- ``"ball"`` — the angular reading of the issue: a ball joint at the pad's centre of
  curvature (the URDF sphere's centre, R behind c along the normal), range ``α = r / R``, the
  angle through which the pad turns while its contact material point moves by r (so both
  readings bound the same travel, r, at the surface). The placement: at the centre of
  curvature the joint keeps the pad's surface where the model has it (a turned sphere is the
  same sphere), whereas a joint at the contact point would turn the pad normal, i.e. widen
  the cone by up to α instead of moving the force line. Stiffness ``k_t R²`` (the same
  surface stiffness seen from the centre), critically damped for the pad's inertia.

Which one reproduces the model — the **slide** pad, the translational reading. Measured by
``studies/sim_agreement.py`` (every variant on the same 600 seeded grasps, README's
physics-agreement table): capsule 98.5 %, slide 99.8 %, ball 67.5 % agreement with the
16-line test. Why, in the model's own terms:

- The slide pad does what sec. II says: the contact moves by up to r on the fingertip while
  the fingertip and its cone stay put (the pad translates, it does not turn). Its one
  disagreement is 0.18° inside a cone edge; 8 of the capsule's 9 near-edge escapes stay held
  with it, also at the capsule's 1 mm threshold (the pad's travel takes the tangential
  motion, the contact itself sticks).
- The ball pad does not: its tangential force rests on a light rotational degree of
  freedom. Free (no stiffness) it is a frictionless pad and every grasp escapes (12 of 12
  seeds tried); with the Mindlin stiffness above, 195 of the 483 grasps the model holds
  escape, at margins up to 18° inside the cones, and none of the failing ones stays. A capsule
  on a ball joint is worse: off its joint's axial position the normal force tips it (a
  cylinder turned about a transverse axis turns its normal), which is why the ball pad is
  the URDF's sphere. Kept as an option, for the record, not as the paper's model.

One fact to read the numbers with: on the harness's tangent grasps the 16-line verdict does
not depend on r (the chord c_B − c_A = R_o (n_A − n_B) is already the bisector of n_A and
−n_B, and no line makes a smaller worst angle with both), so the variants are compared on how
each pad's freedom moves the *physics* off the rigid cone boundary 2λ.

Pad mass: the capsule's volume at the material's datasheet density (specific gravity × 1000
kg/m³; 1070 kg/m³, Ecoflex's specific gravity 1.07 from Smooth-On's datasheet, when the
material has none). It sets only the pad's natural frequency (the slide pad's ≈ 50–100 Hz, resolved by
the 1 ms timestep), never a static equilibrium.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..contact.materials import SoftContact
from ..errors import InvalidInput

__all__ = ["PAD_VARIANTS", "PadJoint", "pad_holder", "pad_joint", "tangential_stiffness"]

#: The pad variants of :attr:`graspopt.sim.model.SimSettings.pad` (module docstring); "slide" is the paper's model.
PAD_VARIANTS = ("capsule", "slide", "ball")
#: Density of a material without a datasheet [kg/m³] (Smooth-On Ecoflex 00-30, specific gravity 1.07).
_DEFAULT_DENSITY = 1070.0


def tangential_stiffness(contact: SoftContact) -> float:
    """Mindlin's tangential stiffness ``k_t = 8 a G*`` of the Hertzian patch [N/m] (module docstring).

    Raises:
        InvalidInput: a contact without a Young's modulus (no Hertz patch).
    """
    m = contact.material
    if contact.model != "hertz" or m.youngs_modulus is None:
        raise InvalidInput(
            f"material {m.name!r}: expected a Hertz contact (a Young's modulus) for the clearance pad's "
            f"stiffness, got a {contact.model!r} clearance radius"
        )
    nu = m.poisson_ratio
    shear = m.youngs_modulus / (2.0 * (1.0 + nu))
    return 8.0 * contact.clearance_radius * shear / (2.0 - nu)


@dataclass(frozen=True)
class PadJoint:
    """The joint between the distal link and a clearance pad.

    Attributes:
        variant: ``"slide"`` or ``"ball"``.
        limit: Slide travel ±r [m], or the ball's range α = r / R [rad].
        stiffness: k_t [N/m] (slide) or k_t R² [N m/rad] (ball).
        damping: Critical for the pad's mass [N s/m] or inertia about the joint [N m s/rad].
        mass: The pad's mass [kg].
        inertia: Its principal inertia about its centre, axes of the contact frame [kg m²].
    """

    variant: str
    limit: float
    stiffness: float
    damping: float
    mass: float
    inertia: tuple[float, float, float]


def pad_joint(variant: str, contact: SoftContact, fingertip_radius: float, half_length: float) -> PadJoint:
    """The joint of a clearance pad of radius R = ``fingertip_radius`` [m] and straight half-length [m].

    Raises:
        InvalidInput: an unknown variant or ``"capsule"`` (no joint); a contact without Hertz stiffness.
    """
    if variant not in PAD_VARIANTS[1:]:
        raise InvalidInput(f"pad: expected one of {PAD_VARIANTS[1:]} for a jointed pad, got {variant!r}")
    big_r, h = float(fingertip_radius), float(half_length)
    sheet = contact.material.datasheet
    rho = 1000.0 * sheet.specific_gravity if sheet is not None else _DEFAULT_DENSITY
    m_cyl = rho * math.pi * big_r**2 * 2.0 * h
    m_caps = rho * 4.0 / 3.0 * math.pi * big_r**3
    # Solid capsule along z (contact frame): cylinder plus two hemispheres.
    i_zz = m_cyl * big_r**2 / 2.0 + m_caps * 2.0 * big_r**2 / 5.0
    i_xx = m_cyl * (big_r**2 / 4.0 + (2.0 * h) ** 2 / 12.0) + m_caps * (2.0 * big_r**2 / 5.0 + h**2 + 0.75 * h * big_r)
    mass = m_cyl + m_caps
    k_t = tangential_stiffness(contact)
    r = contact.clearance_radius
    if variant == "slide":
        return PadJoint("slide", r, k_t, 2.0 * math.sqrt(k_t * mass), mass, (i_xx, i_xx, i_zz))
    k = k_t * big_r**2
    return PadJoint("ball", r / big_r, k, 2.0 * math.sqrt(k * min(i_xx, i_zz)), mass, (i_xx, i_xx, i_zz))


def pad_holder(
    body: Any,
    finger: str,
    variant: str,
    contact: SoftContact,
    fingertip_radius: float,
    pad_pos: list[float],
    half_length: float,
) -> tuple[Any, list[float], bool]:
    """The body that carries finger's pad geom, the geom's position in it [m], and whether it is a capsule.

    Args:
        body: The finger's contact body (its frame: origin at the contact point c, x the pad
            normal, z along L4).
        finger: The finger's name (names the new body and joints ``{finger}_pad_*``).
        variant: One of :data:`PAD_VARIANTS`.
        contact: The resolved material (r, E, ν).
        fingertip_radius: The pad radius R [m].
        pad_pos: The capsule's centre in the contact body [m].
        half_length: The capsule's straight half-length [m].

    Returns:
        ``(body, pad_pos, True)`` unchanged for ``"capsule"``; else the new pad body on its
        joint, the pad's centre in that body, and whether the pad stays a capsule (the slide
        pad; the ball pad is the URDF's sphere of radius R on its centre, module docstring).
    """
    if variant == "capsule":
        return body, pad_pos, True
    import mujoco  # the caller (sim.model) already required it

    j = pad_joint(variant, contact, fingertip_radius, half_length)
    holder = body.add_body()
    holder.name = f"{finger}_pad_body"
    origin = [0.0, 0.0, 0.0] if variant == "slide" else [-float(fingertip_radius), 0.0, 0.0]
    holder.pos = origin
    local = [p - o for p, o in zip(pad_pos, origin, strict=True)]
    holder.explicitinertial = True
    holder.mass = j.mass
    holder.ipos = local
    holder.inertia = list(j.inertia)
    axes = (("t1", [0.0, 1.0, 0.0]), ("t2", [0.0, 0.0, 1.0])) if variant == "slide" else (("ball", None),)
    for tag, axis in axes:
        joint = holder.add_joint()
        joint.name = f"{finger}_pad_{tag}"
        if axis is None:
            joint.type = mujoco.mjtJoint.mjJNT_BALL
            joint.range = [0.0, j.limit]
        else:
            joint.type = mujoco.mjtJoint.mjJNT_SLIDE
            joint.axis = axis
            joint.range = [-j.limit, j.limit]
        joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        joint.stiffness = [j.stiffness, 0.0, 0.0]  # MuJoCo 4: (linear, higher-order terms)
        joint.damping = [j.damping, 0.0, 0.0]
    return holder, local, variant == "slide"
