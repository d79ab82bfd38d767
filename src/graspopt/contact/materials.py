"""Fingertip materials, and the soft-contact parameters (r, μ) they give.

A soft fingertip enters the grasp model (model.md, "Soft fingertip contact") through two
numbers: the clearance radius r [m] of the spherical joint with clearance, and the friction
coefficient μ (friction-cone half-angle λ = atan μ [rad]). This module keeps the materials
that set them and resolves a material into a :class:`SoftContact` ``(r, μ)`` that the
equilibrium test and the planner take.

The clearance radius comes from a stated model, not a per-material constant: the Hertz
contact radius of a fingertip sphere of radius R pressed with a grip force F into a rigid
object, ``a = (3 F R / (4 E*))^(1/3)``, ``E* = E / (1 − ν²)`` (see
:func:`hertz_contact_radius`). R and F default to :data:`DEFAULT_FINGERTIP_RADIUS` and
:data:`DEFAULT_GRIP_FORCE`; r can also be given directly.

The paper's fingertips are three Smooth-On silicones: Dragon Skin 30 (Shore 30A), Ecoflex
00-50 and Ecoflex 00-30. The paper (sec. IV-A) prints their hardness as "30A, 5000, and
3000": the last two are a misprint of Shore 00-50 and Shore 00-30 (the Ecoflex grades are
named after their Shore 00 hardness). Their elastic moduli come from the 100 % modulus of
Smooth-On's technical bulletins (:func:`neo_hookean_youngs_modulus`). No datasheet gives μ
against the paper's (unknown) object, so μ is fitted to the paper's Table I with
:func:`fit_friction_to_domain`, at import time, from the Hertz radius at the defaults.

Registered names: ``dragon-skin-30``, ``ecoflex-00-50``, ``ecoflex-00-30``. A user-defined
:class:`Material` works wherever a built-in one does, registered (:func:`register_material`)
or passed as an instance.
"""

from __future__ import annotations

import math
import numbers
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from ..errors import InvalidInput, UnknownMaterial
from ..model.generator import PROTOTYPE

__all__ = [
    "DEFAULT_CONTACT_DISTANCE",
    "DEFAULT_FINGERTIP_RADIUS",
    "DEFAULT_GRIP_FORCE",
    "DEFAULT_OBJECT_MASS",
    "PAPER_SPHERE_DIAMETER",
    "TABLE_I_THETA1_DOMAIN_DEG",
    "TABLE_II_THETA1_DOMAIN_DEG",
    "Datasheet",
    "Material",
    "SoftContact",
    "clearance_radius",
    "fit_friction_to_domain",
    "get_material",
    "hertz_contact_radius",
    "materials",
    "neo_hookean_youngs_modulus",
    "register_material",
    "resolve_contact",
    "unregister_material",
]

# --------------------------------------------------------------------------------------------
# Constants
# --------------------------------------------------------------------------------------------

PSI = 6894.757293168361  # Pa per psi: 1 lbf / in² = 4.4482216152605 N / 0.0254² m² (exact)
STANDARD_GRAVITY = 9.80665  # m/s²: standard acceleration of gravity (3rd CGPM, 1901)

#: Diameter of the paper's test sphere [m]: "a 70 mm sphere" (Figs. 1, 8, 10; sec. IV).
PAPER_SPHERE_DIAMETER = 0.070

#: Table I of the paper: θ1 domain "by considering that the contact forces can be moved to
#: the edges of friction cones", [lower, upper] in degrees, per material name.
TABLE_I_THETA1_DOMAIN_DEG: Mapping[str, tuple[float, float]] = MappingProxyType(
    {
        "dragon-skin-30": (-32.0, 32.0),  # paper, Table I
        "ecoflex-00-50": (-38.0, 38.0),  # paper, Table I ("Ecoflex 50")
        "ecoflex-00-30": (-42.0, 42.0),  # paper, Table I ("Ecoflex 30")
    }
)

#: Table II of the paper: experimental θ1 domain (mean of 5 trials; the base motor turns θ1
#: until the object drops), [lower, upper] in degrees, per material name.
TABLE_II_THETA1_DOMAIN_DEG: Mapping[str, tuple[float, float]] = MappingProxyType(
    {
        "dragon-skin-30": (-28.5, 28.0),  # paper, Table II
        "ecoflex-00-50": (-31.0, 32.3),  # paper, Table II ("Ecoflex 50")
        "ecoflex-00-30": (-35.6, 35.0),  # paper, Table II ("Ecoflex 30")
    }
)

#: Distance between the two contacts in the paper's start [m]: the sphere's diameter (the
#: fingertips touch the sphere at the two ends of a diameter). Used for γ0 = atan(2r/d).
DEFAULT_CONTACT_DISTANCE = PAPER_SPHERE_DIAMETER

#: Default fingertip radius R of the Hertz model [m]: the prototype's pad radius,
#: ``hands.PROTOTYPE.fingertip_radius`` (the paper gives no fingertip dimensions).
DEFAULT_FINGERTIP_RADIUS = PROTOTYPE.fingertip_radius

# PLA density 1240 kg/m³ (NatureWorks Ingeo 4043D datasheet, 1.24 g/cm³), as for the links of
# hands.PROTOTYPE: a solid 3-D printed 70 mm sphere is the heaviest plausible test object
# (a printed one with partial infill is lighter), so the default grip force errs on the firm side.
_PLA_DENSITY = 1240.0

#: Mass of the default object [kg]: a solid PLA sphere of 70 mm, ρ π d³ / 6 ≈ 0.2227 kg.
DEFAULT_OBJECT_MASS = _PLA_DENSITY * math.pi / 6.0 * PAPER_SPHERE_DIAMETER**3

#: Default grip force F of the Hertz model [N], per fingertip: the weight of
#: :data:`DEFAULT_OBJECT_MASS`, m g ≈ 2.184 N. Two fingertips pressing with F each hold the
#: sphere against gravity by friction when 2 μ F ≥ m g, i.e. for every μ ≥ 0.5; the fitted μ
#: of the three built-in materials (0.54–0.68) all pass, with 7–37 % to spare
#: (tests/test_materials.py checks it). The safety lies in the mass (a solid sphere).
DEFAULT_GRIP_FORCE = DEFAULT_OBJECT_MASS * STANDARD_GRAVITY

_SHORE_SCALES = ("00", "A", "D")
_NAME_RE = re.compile(r"^[a-z0-9]+(?:-[a-z0-9]+)*$")
_CONTACT_MODELS = ("hertz", "material", "given")


# --------------------------------------------------------------------------------------------
# Input checks
# --------------------------------------------------------------------------------------------


def _real(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InvalidInput(f"{name}: expected a real number, got {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise InvalidInput(f"{name}: expected a finite number, got {x!r}")
    return x


def _positive(name: str, value: object, unit: str = "") -> float:
    x = _real(name, value)
    if x <= 0.0:
        raise InvalidInput(f"{name}: expected a value > 0{unit}, got {x!r}")
    return x


def _non_negative(name: str, value: object, unit: str = "") -> float:
    x = _real(name, value)
    if x < 0.0:
        raise InvalidInput(f"{name}: expected a value >= 0{unit}, got {x!r}")
    return x


def _poisson(value: object) -> float:
    nu = _real("poisson_ratio", value)
    if not -1.0 < nu <= 0.5:
        raise InvalidInput(f"poisson_ratio: expected -1 < ν <= 0.5, got {nu!r}")
    return nu


def _shore_text(hardness: float, scale: str) -> str:
    return f"Shore 00-{hardness:g}" if scale == "00" else f"Shore {hardness:g}{scale}"


def _slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", text.strip().lower()).strip("-")


# --------------------------------------------------------------------------------------------
# Data types
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Datasheet:
    """Values as printed in a manufacturer's technical bulletin, in the bulletin's units.

    Attributes:
        title: The bulletin's title (the source).
        shore_hardness: Shore hardness number.
        shore_scale: Shore scale, ``"00"``, ``"A"`` or ``"D"``.
        tensile_strength_psi: Tensile strength (ASTM D-412) [psi].
        modulus_100_psi: 100 % modulus, the nominal stress at 100 % elongation (ASTM D-412) [psi].
        elongation_at_break_pct: Elongation at break (ASTM D-412) [%].
        specific_gravity: Specific gravity (ASTM D-1475) [-].
    """

    title: str
    shore_hardness: float
    shore_scale: str
    tensile_strength_psi: float
    modulus_100_psi: float
    elongation_at_break_pct: float
    specific_gravity: float

    @property
    def modulus_100(self) -> float:
        """100 % modulus [Pa]."""
        return self.modulus_100_psi * PSI

    @property
    def tensile_strength(self) -> float:
        """Tensile strength [Pa]."""
        return self.tensile_strength_psi * PSI


@dataclass(frozen=True)
class Material:
    """A fingertip material: what sets the clearance radius r and the friction coefficient μ.

    r comes from the Hertz model (:func:`clearance_radius`) when ``youngs_modulus`` is given,
    or is fixed by ``clearance_radius``; at least one of the two is required, and a fixed
    ``clearance_radius`` takes precedence.

    Attributes:
        name: Registry name: lowercase letters, digits and ``-`` (e.g. ``"dragon-skin-30"``).
        friction_coefficient: Coulomb friction coefficient μ against the object (> 0).
        youngs_modulus: Small-strain Young's modulus E [Pa] (> 0), or None.
        poisson_ratio: Poisson ratio ν (−1 < ν <= 0.5); 0.5 = incompressible.
        clearance_radius: A fixed clearance radius r [m] (>= 0), or None to use Hertz.
        display_name: Human-readable name (defaults to ``name``).
        shore_hardness: Shore hardness number (0..100), or None.
        shore_scale: ``"00"``, ``"A"`` or ``"D"`` (with ``shore_hardness``), or None.
        sources: Provenance of each number, by field name (read-only mapping).
        datasheet: The manufacturer's values the numbers were derived from, or None.
    """

    name: str
    friction_coefficient: float
    youngs_modulus: float | None = None
    poisson_ratio: float = 0.5
    clearance_radius: float | None = None
    display_name: str = ""
    shore_hardness: float | None = None
    shore_scale: str | None = None
    sources: Mapping[str, str] = field(default_factory=dict, hash=False, repr=False)
    datasheet: Datasheet | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not _NAME_RE.match(self.name):
            slug = _slug(self.name) if isinstance(self.name, str) else ""
            hint = f"; try {slug!r}" if slug else ""
            raise InvalidInput(
                f"name: expected lowercase letters, digits and '-' (e.g. 'dragon-skin-30'), got {self.name!r}{hint}"
            )
        set_ = object.__setattr__
        mu = _positive("friction_coefficient", self.friction_coefficient)
        set_(self, "friction_coefficient", mu)
        set_(self, "poisson_ratio", _poisson(self.poisson_ratio))
        if self.youngs_modulus is None and self.clearance_radius is None:
            raise InvalidInput(
                f"material {self.name!r}: expected youngs_modulus [Pa] (Hertz radius) or a fixed "
                "clearance_radius [m], got neither"
            )
        if self.youngs_modulus is not None:
            set_(self, "youngs_modulus", _positive("youngs_modulus", self.youngs_modulus, " Pa"))
        if self.clearance_radius is not None:
            r = _non_negative("clearance_radius", self.clearance_radius, " m")
            set_(self, "clearance_radius", r)
        if (self.shore_hardness is None) != (self.shore_scale is None):
            raise InvalidInput(
                "shore_hardness / shore_scale: expected both or neither, got "
                f"{self.shore_hardness!r} / {self.shore_scale!r}"
            )
        if self.shore_scale is not None:
            if self.shore_scale not in _SHORE_SCALES:
                raise InvalidInput(f"shore_scale: expected one of {_SHORE_SCALES}, got {self.shore_scale!r}")
            hardness = _real("shore_hardness", self.shore_hardness)
            if not 0.0 <= hardness <= 100.0:
                raise InvalidInput(f"shore_hardness: expected 0..100, got {hardness!r}")
            set_(self, "shore_hardness", hardness)
        if not isinstance(self.display_name, str):
            raise InvalidInput(f"display_name: expected a str, got {self.display_name!r}")
        if not self.display_name:
            set_(self, "display_name", self.name)
        if not isinstance(self.sources, Mapping):
            raise InvalidInput(f"sources: expected a mapping field name -> str, got {self.sources!r}")
        set_(self, "sources", MappingProxyType({str(k): str(v) for k, v in self.sources.items()}))
        if self.datasheet is not None and not isinstance(self.datasheet, Datasheet):
            raise InvalidInput(f"datasheet: expected a Datasheet or None, got {self.datasheet!r}")

    @property
    def friction_angle(self) -> float:
        """Friction-cone half-angle λ = atan μ [rad]."""
        return math.atan(self.friction_coefficient)

    @property
    def hardness(self) -> str:
        """Shore hardness as text, e.g. ``"Shore 00-30"`` or ``"Shore 30A"`` ("" if unknown)."""
        if self.shore_scale is None or self.shore_hardness is None:
            return ""
        return _shore_text(self.shore_hardness, self.shore_scale)


@dataclass(frozen=True)
class SoftContact:
    """The soft-contact parameters a grasp model needs, resolved from a material.

    Build it with :func:`resolve_contact`. Equal for both fingertips of a grasp.

    Attributes:
        material: The material it was resolved from.
        clearance_radius: Radius r of the clearance sphere about the contact point [m] (>= 0).
        friction_coefficient: Friction coefficient μ (> 0).
        model: Where r came from: ``"hertz"`` (Hertz radius at ``fingertip_radius`` and
            ``grip_force``), ``"material"`` (the material's fixed r) or ``"given"`` (passed in).
        fingertip_radius: R of the Hertz model [m], or None when r was not computed.
        grip_force: F of the Hertz model [N], or None when r was not computed.
    """

    material: Material
    clearance_radius: float
    friction_coefficient: float
    model: str = "given"
    fingertip_radius: float | None = None
    grip_force: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.material, Material):
            raise InvalidInput(f"material: expected a Material, got {self.material!r}")
        set_ = object.__setattr__
        r = _non_negative("clearance_radius", self.clearance_radius, " m")
        set_(self, "clearance_radius", r)
        mu = _positive("friction_coefficient", self.friction_coefficient)
        set_(self, "friction_coefficient", mu)
        if self.model not in _CONTACT_MODELS:
            raise InvalidInput(f"model: expected one of {_CONTACT_MODELS}, got {self.model!r}")

    @property
    def friction_angle(self) -> float:
        """Friction-cone half-angle λ = atan μ [rad]."""
        return math.atan(self.friction_coefficient)


# --------------------------------------------------------------------------------------------
# Models
# --------------------------------------------------------------------------------------------


def neo_hookean_youngs_modulus(modulus_100: float) -> float:
    """Young's modulus from a datasheet's 100 % modulus, incompressible neo-Hookean model.

    In uniaxial tension an incompressible neo-Hookean solid of shear modulus G = E/3 carries
    the nominal stress s(λ) = G (λ − 1/λ²); the 100 % modulus is s at stretch λ = 2,
    s = (E/3)(2 − 1/4) = 7E/12, so E = 12 s / 7. (The small-strain reading s ≈ E·ε would give
    E = s; silicones stiffen little up to λ = 2, and the neo-Hookean fit is the usual one.)

    Args:
        modulus_100: Nominal stress at 100 % elongation [Pa] (> 0).

    Returns:
        Young's modulus E [Pa].

    Raises:
        InvalidInput: ``modulus_100`` is not finite and > 0.
    """
    return 12.0 / 7.0 * _positive("modulus_100", modulus_100, " Pa")


def hertz_contact_radius(
    grip_force: float,
    fingertip_radius: float,
    youngs_modulus: float,
    poisson_ratio: float = 0.5,
) -> float:
    """Hertz contact radius of an elastic sphere pressed into a rigid body.

    ``a = (3 F R / (4 E*))^(1/3)`` with ``E* = E / (1 − ν²)`` (the rigid counterpart adds
    nothing to 1/E*). Hertz theory is a small-strain theory: it is accurate for a << R and
    only indicative beyond a/R ≈ 0.3 (the soft Ecoflex grades reach a/R ≈ 0.45 at the
    defaults); a >= R is outside any reading of it and raises.

    Args:
        grip_force: Normal force F pressing the fingertip into the object [N] (> 0).
        fingertip_radius: Radius R of the fingertip sphere [m] (> 0).
        youngs_modulus: Young's modulus E of the fingertip [Pa] (> 0).
        poisson_ratio: Poisson ratio ν of the fingertip (−1 < ν <= 0.5).

    Returns:
        Contact radius a [m].

    Raises:
        InvalidInput: An argument is out of range, or a >= R.
    """
    f = _positive("grip_force", grip_force, " N")
    r_tip = _positive("fingertip_radius", fingertip_radius, " m")
    e = _positive("youngs_modulus", youngs_modulus, " Pa")
    nu = _poisson(poisson_ratio)
    e_star = e / (1.0 - nu * nu)
    a = (3.0 * f * r_tip / (4.0 * e_star)) ** (1.0 / 3.0)
    if a >= r_tip:
        f_max = 4.0 * e_star * r_tip**2 / 3.0  # a = R at this force
        raise InvalidInput(
            f"Hertz contact radius {a * 1e3:.3f} mm would reach the fingertip radius "
            f"{r_tip * 1e3:.3f} mm: expected grip_force < {f_max:.4g} N for this fingertip, "
            f"got {f:.4g} N (or give clearance_radius directly)"
        )
    return a


def fit_friction_to_domain(half_width_rad: float, clearance_radius: float, contact_distance: float) -> float:
    """Friction coefficient that gives a θ1 main domain of ±``half_width_rad``.

    In the paper's start (model.md, "The θ1 domain") the main domain is ±(λ + γ0) with
    γ0 = atan(2r/d); so λ = half-width − γ0 and μ = tan λ.

    Args:
        half_width_rad: Half-width of the symmetric θ1 main domain [rad] (0 < w < π/2).
        clearance_radius: Clearance radius r [m] (>= 0).
        contact_distance: Distance d between the two contacts [m] (> 0).

    Returns:
        μ (> 0).

    Raises:
        InvalidInput: An argument is out of range, or the half-width is not larger than γ0
            (no positive friction angle fits it).
    """
    w = _real("half_width_rad", half_width_rad)
    if not 0.0 < w < math.pi / 2:
        raise InvalidInput(f"half_width_rad: expected 0 < w < π/2 rad, got {w!r}")
    r = _non_negative("clearance_radius", clearance_radius, " m")
    d = _positive("contact_distance", contact_distance, " m")
    gamma0 = math.atan(2.0 * r / d)
    lam = w - gamma0
    if lam <= 0.0:
        raise InvalidInput(
            f"half_width_rad: expected a half-width > γ0 = atan(2r/d) = {gamma0:.6f} rad "
            f"(r = {r:.6g} m, d = {d:.6g} m), got {w!r}"
        )
    return math.tan(lam)


# --------------------------------------------------------------------------------------------
# Registry
# --------------------------------------------------------------------------------------------

_REGISTRY: dict[str, Material] = {}
_BUILTIN: set[str] = set()


def get_material(name_or_material: str | Material) -> Material:
    """The registered material of a name, or the material itself.

    Names are matched after lowercasing and turning spaces / underscores into ``-``, so
    ``"Dragon Skin 30"`` and ``"ECOFLEX_00_30"`` work.

    Args:
        name_or_material: A registered name or a :class:`Material` (returned as is,
            registered or not).

    Returns:
        The material.

    Raises:
        UnknownMaterial: No material of that name is registered (the message lists them).
        InvalidInput: The argument is neither a str nor a Material.
    """
    if isinstance(name_or_material, Material):
        return name_or_material
    if not isinstance(name_or_material, str):
        raise InvalidInput(f"material: expected a material name (str) or a Material, got {name_or_material!r}")
    found = _REGISTRY.get(_slug(name_or_material))
    if found is None:
        raise UnknownMaterial(name_or_material, _REGISTRY)
    return found


def register_material(material: Material, *, overwrite: bool = False) -> Material:
    """Register a user-defined material under its name.

    Args:
        material: The material.
        overwrite: Replace a user-registered material of the same name. The built-in
            materials cannot be replaced (results elsewhere are calibrated on them).

    Returns:
        The material.

    Raises:
        InvalidInput: Not a Material; the name is taken and ``overwrite`` is False; or the
            name is a built-in one.
    """
    if not isinstance(material, Material):
        raise InvalidInput(f"material: expected a Material, got {material!r}")
    if material.name in _BUILTIN:
        raise InvalidInput(
            f"material {material.name!r} is built in and cannot be replaced: expected a new "
            f"name, e.g. {material.name + '-custom'!r}"
        )
    if material.name in _REGISTRY and not overwrite:
        raise InvalidInput(
            f"material {material.name!r} is already registered: expected overwrite=True to replace it, or a new name"
        )
    _REGISTRY[material.name] = material
    return material


def unregister_material(name: str | Material) -> Material:
    """Remove a user-registered material and return it.

    Args:
        name: Its registered name, or the registered :class:`Material` itself.

    Returns:
        The material that was removed.

    Raises:
        UnknownMaterial: No material of that name is registered.
        InvalidInput: It is a built-in material.
    """
    material = get_material(name)
    if material.name in _BUILTIN:
        raise InvalidInput(f"material {material.name!r} is built in: expected a user-registered one")
    if _REGISTRY.get(material.name) is not material:
        raise UnknownMaterial(material.name, _REGISTRY)
    return _REGISTRY.pop(material.name)


def materials() -> tuple[Material, ...]:
    """All registered materials, built-in ones first, in registration order."""
    return tuple(_REGISTRY.values())


# --------------------------------------------------------------------------------------------
# Resolving a contact
# --------------------------------------------------------------------------------------------


def clearance_radius(
    material: str | Material,
    fingertip_radius: float | None = None,
    grip_force: float | None = None,
) -> float:
    """Clearance radius r of a material's fingertip [m].

    The Hertz contact radius (:func:`hertz_contact_radius`) of a fingertip of radius R
    pressed with the grip force F into a rigid object, or the material's fixed
    ``clearance_radius`` if it has one.

    Args:
        material: A registered name or a :class:`Material`.
        fingertip_radius: R [m]; None means :data:`DEFAULT_FINGERTIP_RADIUS` (the
            prototype's pad radius, 10 mm).
        grip_force: F per fingertip [N]; None means :data:`DEFAULT_GRIP_FORCE` (the weight of
            a solid PLA 70 mm sphere, ≈ 2.18 N).

    Returns:
        r [m].

    Raises:
        UnknownMaterial: Unknown material name.
        InvalidInput: Bad R or F; or R / F given for a material whose r is fixed (they would
            have no effect).
    """
    return resolve_contact(material, fingertip_radius, grip_force).clearance_radius


def resolve_contact(
    material: str | Material | SoftContact,
    fingertip_radius: float | None = None,
    grip_force: float | None = None,
    clearance_radius: float | None = None,
    friction_coefficient: float | None = None,
) -> SoftContact:
    """Resolve a material (and the contact's conditions) into its soft-contact parameters.

    r is, in this order: ``clearance_radius`` if given; the material's fixed
    ``clearance_radius`` if it has one; else the Hertz radius at ``fingertip_radius`` and
    ``grip_force`` (defaults as in :func:`clearance_radius`). μ is ``friction_coefficient``
    if given, else the material's. A :class:`SoftContact` passes through unchanged.

    Args:
        material: A registered name, a :class:`Material` or a :class:`SoftContact`.
        fingertip_radius: R of the Hertz model [m] (> 0), or None for the default.
        grip_force: F of the Hertz model [N] (> 0), or None for the default.
        clearance_radius: r given directly [m] (>= 0), or None.
        friction_coefficient: μ given directly (> 0), or None for the material's.

    Returns:
        The :class:`SoftContact`.

    Raises:
        UnknownMaterial: Unknown material name.
        InvalidInput: A value out of range or NaN; R / F together with a given or fixed r
            (they would have no effect); overrides together with a SoftContact.
    """
    hertz_args = fingertip_radius is not None or grip_force is not None
    if isinstance(material, SoftContact):
        if hertz_args or clearance_radius is not None or friction_coefficient is not None:
            raise InvalidInput(
                "expected a material name or Material when overriding the contact's "
                "parameters, got a SoftContact (resolve from contact.material instead)"
            )
        return material
    mat = get_material(material)
    mu = mat.friction_coefficient if friction_coefficient is None else friction_coefficient
    fixed = clearance_radius if clearance_radius is not None else mat.clearance_radius
    if fixed is not None:
        if hertz_args:
            which = (
                "given clearance_radius"
                if clearance_radius is not None
                else f"fixed clearance_radius of material {mat.name!r}"
            )
            raise InvalidInput(
                f"fingertip_radius / grip_force: expected None with a {which}, got "
                f"{fingertip_radius!r} / {grip_force!r}"
            )
        model = "given" if clearance_radius is not None else "material"
        return SoftContact(mat, fixed, mu, model=model)
    youngs = mat.youngs_modulus
    if youngs is None:  # pragma: no cover - a Material has E or a fixed r
        raise InvalidInput(f"material {mat.name!r}: expected a youngs_modulus, got None")
    big_r = DEFAULT_FINGERTIP_RADIUS if fingertip_radius is None else fingertip_radius
    force = DEFAULT_GRIP_FORCE if grip_force is None else grip_force
    r = hertz_contact_radius(force, big_r, youngs, mat.poisson_ratio)
    return SoftContact(mat, r, mu, model="hertz", fingertip_radius=float(big_r), grip_force=float(force))


# --------------------------------------------------------------------------------------------
# The paper's three silicones
# --------------------------------------------------------------------------------------------

# Smooth-On technical bulletins, the table row of each grade (values at 7 days, 73 °F/23 °C).
# Read from the bulletins' rows as quoted verbatim (pdftotext) in public code, and checked
# against a second independent public table; re-check against the PDFs when they are at hand.
_DRAGON_SKIN_TB = (
    "Smooth-On, Dragon Skin\u2122 Series: Addition Cure Silicone Rubber Compounds, "
    "technical bulletin (DRAGON_SKIN_SERIES_TB.pdf)"
)
_ECOFLEX_TB = "Smooth-On, Ecoflex\u2122 Series technical bulletin (ECOFLEX_SERIES_TB.pdf)"

_DATASHEETS = {
    # Dragon Skin 30: Shore 30A, 500 psi, 100 % modulus 86 psi, 364 %, SG 1.08 (Dragon Skin TB)
    "dragon-skin-30": Datasheet(_DRAGON_SKIN_TB, 30.0, "A", 500.0, 86.0, 364.0, 1.08),
    # Ecoflex 00-50: Shore 00-50, 315 psi, 100 % modulus 12 psi, 980 %, SG 1.07 (Ecoflex TB)
    "ecoflex-00-50": Datasheet(_ECOFLEX_TB, 50.0, "00", 315.0, 12.0, 980.0, 1.07),
    # Ecoflex 00-30: Shore 00-30, 200 psi, 100 % modulus 10 psi, 900 %, SG 1.07 (Ecoflex TB)
    "ecoflex-00-30": Datasheet(_ECOFLEX_TB, 30.0, "00", 200.0, 10.0, 900.0, 1.07),
}
_DISPLAY = {
    "dragon-skin-30": "Dragon Skin 30",
    "ecoflex-00-50": "Ecoflex 00-50",
    "ecoflex-00-30": "Ecoflex 00-30",
}
_PAPER_HARDNESS = {"dragon-skin-30": "30A", "ecoflex-00-50": "5000", "ecoflex-00-30": "3000"}

_NU_INCOMPRESSIBLE = 0.5  # Poisson ratio: silicone elastomers are (nearly) incompressible
_FIT_PROVENANCE = (
    "fitted to Table I (±32°/±38°/±42°) by `materials.fit_friction_to_domain`, γ0 from the "
    "Hertz radius at the default R and F"
)


def _paper_silicone(name: str) -> Material:
    sheet = _DATASHEETS[name]
    youngs = neo_hookean_youngs_modulus(sheet.modulus_100)
    r = hertz_contact_radius(DEFAULT_GRIP_FORCE, DEFAULT_FINGERTIP_RADIUS, youngs, _NU_INCOMPRESSIBLE)
    half_width = math.radians(TABLE_I_THETA1_DOMAIN_DEG[name][1])
    mu = fit_friction_to_domain(half_width, r, DEFAULT_CONTACT_DISTANCE)
    misprint = (
        f"; the paper (sec. IV-A) prints {_PAPER_HARDNESS[name]!r}, a misprint of 00-{sheet.shore_hardness:g}"
        if sheet.shore_scale == "00"
        else "; the paper (sec. IV-A) prints '30A'"
    )
    sources = {
        "shore_hardness": (f"{sheet.title}: {_shore_text(sheet.shore_hardness, sheet.shore_scale)}{misprint}"),
        "youngs_modulus": (
            f"12/7 × the 100 % modulus {sheet.modulus_100_psi:g} psi of {sheet.title} "
            "(incompressible neo-Hookean, uniaxial nominal stress at stretch 2 = 7E/12)"
        ),
        "poisson_ratio": "0.5: incompressible elastomer (assumption)",
        "friction_coefficient": _FIT_PROVENANCE,
        "clearance_radius": (
            "Hertz contact radius, `materials.hertz_contact_radius`, at the contact's R and F "
            "(defaults: DEFAULT_FINGERTIP_RADIUS, DEFAULT_GRIP_FORCE)"
        ),
    }
    return Material(
        name=name,
        friction_coefficient=mu,
        youngs_modulus=youngs,
        poisson_ratio=_NU_INCOMPRESSIBLE,
        display_name=_DISPLAY[name],
        shore_hardness=sheet.shore_hardness,
        shore_scale=sheet.shore_scale,
        sources=sources,
        datasheet=sheet,
    )


for _name in ("dragon-skin-30", "ecoflex-00-50", "ecoflex-00-30"):
    _REGISTRY[_name] = _paper_silicone(_name)
    _BUILTIN.add(_name)
del _name
