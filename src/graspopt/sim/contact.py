"""A fingertip material (E, ν, μ) as MuJoCo contact parameters — the one mapping.

MuJoCo has no contact stiffness in N/m: a contact is a *soft constraint* (MuJoCo
documentation, "Computation → Soft constraints"; XML reference, ``solref`` / ``solimp``).
With penetration r, normal velocity v, impedance d (from ``solimp``) and the reference
spring of ``solref = (τ, ζ)`` — ``k = 1/(d_max² τ² ζ²)``, ``b = 2/(d_max τ)`` — the solver
targets the reference acceleration ``a_ref = −b v − k d r`` and regularises the constraint
with ``R = (1 − d)/d · Â``, where Â is the solver's diagonal approximation of the inverse
inertia the contact sees (the sum of the two bodies' translational ``body_invweight0``).
In static equilibrium the constraint force is ``f = a_ref / R``; with a constant impedance
``d = d_max`` (``solimp = (d_max, d_max, ·, ·, ·)``) that is a linear spring::

    f = r / (τ² ζ² (1 − d_max) Â)      so      τ = 1 / (ζ √(K (1 − d_max) Â))

gives the contact any stiffness K [N/m]. (``tests/test_sim.py`` presses an object between
the pads in MuJoCo and checks the measured f / r against K.) When MuJoCo's collider returns
several points for one pad (``points``: a capsule pad parallel to a box face touches it
along a line and gets 2), they share K, ``K / points`` each, so that the pad as a whole has
the same stiffness on a face as on the sphere.

K comes from the material through Hertz theory, the same model that gives the planner its
clearance radius (:func:`graspopt.contact.materials.hertz_contact_radius`): a fingertip of radius R
pressed with the grip force F0 has the contact radius ``a = (3 F0 R / (4 E*))^(1/3)`` and the
penetration ``δ0 = a² / R``. MuJoCo's spring is linear, Hertz's is ``F ∝ δ^(3/2)``; we take
the secant through the operating point, ``K = F0 / δ0``, so that at the design grip force
the simulated penetration is Hertz's (stiffer than Hertz below F0, softer above).

Friction, with ``condim = 6`` (sliding, torsional and rolling) and MuJoCo's elliptic cone:

- sliding: μ of the material, in both tangent directions;
- torsional (spin) [m]: ``3π/16 · μ · a`` — the twisting moment that slips a Hertzian
  contact patch of radius a under Coulomb friction, ``M = (3π/16) μ F a`` (Johnson,
  *Contact Mechanics*, 1985, torsion of elastic spheres in contact);
- rolling [m]: ``a / 3`` — the tilting moment at which a patch of radius a starts to lift
  at its edge, ``M = F a / 3`` (the tilted rigid flat punch, Johnson 1985); a soft pad
  resists rolling up to about this.

In the elliptic cone these share one ellipse (``‖(f_t/μ, M_spin/μ_s, M_roll/μ_r)‖ ≤ f_n``),
so a contact that carries a moment can carry less tangential force.

A soft friction constraint creeps: a sticking contact under a tangential load f_t slides at
``v ≈ R_f f_t / b_f``. ``solreffriction`` with the smallest time constant MuJoCo accepts
(2 timesteps) and ``impratio`` (which divides R_f) keep it to hundredths of a millimetre per
second; it is a property of the solver, not of the silicone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..contact.materials import Material, SoftContact, resolve_contact
from ..errors import InvalidInput

__all__ = [
    "DEFAULT_DAMPING_RATIO",
    "DEFAULT_IMPEDANCE",
    "DEFAULT_IMPRATIO",
    "DEFAULT_TIMESTEP",
    "MujocoContact",
    "contact_parameters",
]

#: Simulation timestep [s]: 1 ms resolves the stiffest contact (Dragon Skin 30, τ ≈ 50 ms)
#: and the joint servos (≈ 50 Hz) with tens of steps per period.
DEFAULT_TIMESTEP = 0.001
#: Constant contact impedance d_max: close to MuJoCo's maximum (0.9999) so that R is small
#: (little creep), far enough from it to keep the solver well conditioned. Our choice.
DEFAULT_IMPEDANCE = 0.99
#: Damping ratio ζ of the normal contact spring: critical, so a squeezed pad neither bounces
#: nor oscillates (MuJoCo's default is 1 too).
DEFAULT_DAMPING_RATIO = 1.0
#: MuJoCo's ``impratio``: frictional / normal impedance ratio of elliptic cones; 10 divides
#: the friction creep by 10 (MuJoCo documentation recommends raising it against slip).
DEFAULT_IMPRATIO = 10.0
#: Width of the impedance ramp [m] (solimp[2]); irrelevant with d0 = d_width, kept small.
_IMPEDANCE_WIDTH = 0.001


@dataclass(frozen=True)
class MujocoContact:
    """MuJoCo contact parameters of one fingertip–object pair, with their physical meaning.

    Attributes:
        material: Name of the fingertip material.
        condim: MuJoCo contact dimensionality (6: sliding, torsional and rolling friction).
        friction: MuJoCo ``friction`` of the pair: (μ, μ, spin [m], roll [m], roll [m]).
        solref: ``(τ [s], ζ)`` of the normal direction.
        solimp: ``(d0, d_width, width [m], midpoint, power)``: a constant impedance.
        solreffriction: ``(τ_f [s], ζ_f)`` of the frictional directions.
        stiffness: The pad's normal stiffness K in static equilibrium, all points [N/m].
        points: Number of contact points sharing it.
        hertz_radius: Hertz contact radius a at the grip force [m] (the planner's r).
        penetration: Hertz penetration δ0 = a²/R at the grip force [m].
        grip_force: The design grip force F0 per fingertip [N].
        inverse_mass: Â, the solver's inverse inertia of the contact [1/kg].
    """

    material: str
    condim: int
    friction: tuple[float, float, float, float, float]
    solref: tuple[float, float]
    solimp: tuple[float, float, float, float, float]
    solreffriction: tuple[float, float]
    stiffness: float
    points: int
    hertz_radius: float
    penetration: float
    grip_force: float
    inverse_mass: float


def _positive(name: str, value: float, unit: str) -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise InvalidInput(f"{name}: expected a finite value > 0 {unit}, got {value!r}")
    return v


def contact_parameters(
    material: str | Material | SoftContact,
    inverse_mass: float,
    *,
    fingertip_radius: float | None = None,
    grip_force: float | None = None,
    timestep: float = DEFAULT_TIMESTEP,
    impedance: float = DEFAULT_IMPEDANCE,
    damping_ratio: float = DEFAULT_DAMPING_RATIO,
    points: int = 1,
) -> MujocoContact:
    """Map a fingertip material to MuJoCo contact parameters (module docstring).

    Args:
        material: Material name, :class:`~graspopt.contact.materials.Material`, or a resolved
            :class:`~graspopt.contact.materials.SoftContact` whose Hertz model gives R and F0.
        inverse_mass: Â, the sum of the two bodies' translational ``body_invweight0``
            (``model.body_invweight0[body, 0]``) [1/kg] (> 0).
        fingertip_radius: Hertz fingertip radius R [m]; None: the material module's default
            (the prototype's pad radius).
        grip_force: Design grip force F0 per fingertip [N]; None: the material module's
            default (the weight of the solid PLA 70 mm sphere).
        timestep: Simulation timestep [s]; the time constants must be at least twice it.
        impedance: Constant impedance d_max (0 < d < 1).
        damping_ratio: ζ of the normal contact spring (> 0).
        points: Number of contact points MuJoCo makes between the pad and the object
            (1 on the sphere, 2 on a box face); they share the stiffness.

    Returns:
        The :class:`MujocoContact`.

    Raises:
        InvalidInput: An argument out of range; the material has a fixed clearance radius
            but no Young's modulus (no Hertz stiffness); or the stiffness would need a time
            constant below 2 timesteps (MuJoCo would silently soften it): the message gives
            the largest timestep that works.
        UnknownMaterial: Unknown material name.
    """
    a_hat = _positive("inverse_mass", inverse_mass, "1/kg")
    dt = _positive("timestep", timestep, "s")
    zeta = _positive("damping_ratio", damping_ratio, "")
    if isinstance(points, bool) or not isinstance(points, int) or points < 1:
        raise InvalidInput(f"points: expected an integer >= 1, got {points!r}")
    d = float(impedance)
    if not (math.isfinite(d) and 0.0 < d < 1.0):
        raise InvalidInput(f"impedance: expected 0 < d < 1, got {impedance!r}")
    if isinstance(material, SoftContact):
        if fingertip_radius is not None or grip_force is not None:
            raise InvalidInput(
                "fingertip_radius / grip_force: expected None with a resolved SoftContact (pass the material instead)"
            )
        contact = material
    else:
        contact = resolve_contact(material, fingertip_radius=fingertip_radius, grip_force=grip_force)
    if contact.model != "hertz" or contact.fingertip_radius is None or contact.grip_force is None:
        raise InvalidInput(
            f"material {contact.material.name!r}: expected a Hertz contact (a Young's modulus), "
            f"got a {contact.model!r} clearance radius; the simulation needs the stiffness"
        )
    a = contact.clearance_radius
    big_r = contact.fingertip_radius
    f0 = contact.grip_force
    mu = contact.friction_coefficient
    delta0 = a * a / big_r
    stiffness = f0 / delta0
    tau = 1.0 / (zeta * math.sqrt(stiffness / points * (1.0 - d) * a_hat))
    tau_friction = 2.0 * dt
    if tau < 2.0 * dt:
        raise InvalidInput(
            f"material {contact.material.name!r}: the contact time constant {tau:.4g} s is below "
            f"2 timesteps; expected timestep <= {tau / 2.0:.4g} s, got {dt:.4g} s"
        )
    return MujocoContact(
        material=contact.material.name,
        condim=6,
        friction=(mu, mu, 3.0 * math.pi / 16.0 * mu * a, a / 3.0, a / 3.0),
        solref=(tau, zeta),
        solimp=(d, d, _IMPEDANCE_WIDTH, 0.5, 2.0),
        solreffriction=(tau_friction, 1.0),
        stiffness=stiffness,
        points=points,
        hertz_radius=a,
        penetration=delta0,
        grip_force=f0,
        inverse_mass=a_hat,
    )
