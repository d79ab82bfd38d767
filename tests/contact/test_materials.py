"""Tests of graspopt.contact.materials: Hertz radius, datasheet moduli, the Table I fit, the registry."""

from __future__ import annotations

import dataclasses
import math

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from graspopt.contact import materials as mod
from graspopt.contact.materials import (
    Material,
    SoftContact,
    clearance_radius,
    fit_friction_to_domain,
    get_material,
    hertz_contact_radius,
    materials,
    neo_hookean_youngs_modulus,
    register_material,
    resolve_contact,
    unregister_material,
)
from graspopt.errors import GraspoptError, InvalidInput, UnknownMaterial
from graspopt.model.generator import PROTOTYPE

from helpers import MATERIALS as BUILTIN

SETTINGS = settings(derandomize=True, max_examples=60, deadline=None)

# Independent copies of the inputs, written from the sources, not read from the module.
PSI = 0.45359237 * 9.80665 / 0.0254**2  # Pa: lbm × g / in²
MODULUS_100_PSI = {"dragon-skin-30": 86.0, "ecoflex-00-50": 12.0, "ecoflex-00-30": 10.0}
TABLE_I_HALF_WIDTH_DEG = {"dragon-skin-30": 32.0, "ecoflex-00-50": 38.0, "ecoflex-00-30": 42.0}
SPHERE_D = 0.070  # m
SPHERE_MASS = 1240.0 * (4.0 / 3.0) * math.pi * (SPHERE_D / 2) ** 3  # kg, solid PLA
GRIP_F = SPHERE_MASS * 9.80665  # N
TIP_R = 0.010  # m


@pytest.fixture
def user_material():
    """A user-defined material, registered for the test and removed afterwards."""
    mat = Material(
        name="test-silicone",
        friction_coefficient=0.8,
        youngs_modulus=300e3,
        display_name="Test silicone",
        shore_hardness=10.0,
        shore_scale="A",
        sources={"friction_coefficient": "made up for a test"},
    )
    register_material(mat)
    yield mat
    if "test-silicone" in mod._REGISTRY:
        unregister_material("test-silicone")


def hertz_load(a: float, radius: float, e: float, nu: float) -> float:
    """Hertz load from the load–indentation relation F = (4/3) E* √R δ^(3/2), δ = a²/R."""
    delta = a * a / radius
    return 4.0 / 3.0 * e / (1.0 - nu * nu) * math.sqrt(radius) * delta**1.5


# ---------------------------------------------------------------------------------------------
# Hertz radius
# ---------------------------------------------------------------------------------------------


@SETTINGS
@given(
    force=st.floats(0.01, 20.0),
    radius=st.floats(0.002, 0.05),
    e=st.floats(2e4, 5e7),
    nu=st.floats(0.0, 0.5),
)
def test_hertz_radius_satisfies_load_indentation_relation(force, radius, e, nu):
    f_max = 4.0 / 3.0 * e / (1.0 - nu * nu) * radius**2
    if force >= f_max:
        with pytest.raises(InvalidInput, match="would reach the fingertip radius"):
            hertz_contact_radius(force, radius, e, nu)
        return
    a = hertz_contact_radius(force, radius, e, nu)
    assert 0.0 < a < radius
    assert hertz_load(a, radius, e, nu) == pytest.approx(force, rel=1e-12)


@SETTINGS
@given(force=st.floats(0.05, 5.0), k=st.floats(0.1, 10.0))
def test_radius_scales_with_cube_root_of_force(force, k):
    mat = Material("scaling", friction_coefficient=0.5, youngs_modulus=1e6)
    r1 = clearance_radius(mat, TIP_R, force)
    r2 = clearance_radius(mat, TIP_R, k * force)
    assert r2 / r1 == pytest.approx(k ** (1.0 / 3.0), rel=1e-12)


@SETTINGS
@given(e=st.floats(2e5, 5e6), k=st.floats(0.1, 10.0))
def test_radius_scales_with_inverse_cube_root_of_modulus(e, k):
    soft = Material("a", friction_coefficient=0.5, youngs_modulus=e)
    stiff = Material("b", friction_coefficient=0.5, youngs_modulus=k * e)
    ratio = clearance_radius(stiff, TIP_R, 1.0) / clearance_radius(soft, TIP_R, 1.0)
    assert ratio == pytest.approx(k ** (-1.0 / 3.0), rel=1e-12)


@SETTINGS
@given(force=st.floats(0.05, 3.0), radius=st.floats(0.005, 0.03))
def test_softer_builtin_gives_larger_radius_at_same_R_and_F(force, radius):
    radii = [clearance_radius(name, radius, force) for name in BUILTIN]
    assert radii[0] < radii[1] < radii[2]


def test_default_radius_uses_prototype_fingertip_and_sphere_weight():
    assert mod.DEFAULT_FINGERTIP_RADIUS == PROTOTYPE.fingertip_radius
    assert mod.DEFAULT_GRIP_FORCE == pytest.approx(GRIP_F, rel=1e-12)
    assert mod.DEFAULT_GRIP_FORCE == pytest.approx(2.1839, abs=1e-4)
    for name in BUILTIN:
        assert clearance_radius(name) == clearance_radius(name, TIP_R, GRIP_F)


def test_default_grip_force_holds_the_sphere_with_every_builtin():
    # two fingertips, friction 2 μ F must carry the weight m g
    for name in BUILTIN:
        mu = get_material(name).friction_coefficient
        assert 2.0 * mu * mod.DEFAULT_GRIP_FORCE > SPHERE_MASS * 9.80665


# ---------------------------------------------------------------------------------------------
# Datasheet moduli and the built-ins
# ---------------------------------------------------------------------------------------------


def test_psi_constant():
    assert mod.PSI == pytest.approx(PSI, rel=1e-15)


@SETTINGS
@given(s100=st.floats(1e3, 1e7))
def test_neo_hookean_modulus_reproduces_nominal_stress_at_stretch_two(s100):
    e = neo_hookean_youngs_modulus(s100)
    shear = e / 3.0  # G = E / (2 (1 + ν)), ν = 1/2
    stretch = 2.0
    assert shear * (stretch - stretch**-2) == pytest.approx(s100, rel=1e-13)


def test_builtin_moduli_from_datasheet():
    for name in BUILTIN:
        mat = get_material(name)
        assert mat.datasheet is not None
        assert mat.datasheet.modulus_100_psi == MODULUS_100_PSI[name]
        assert mat.youngs_modulus == pytest.approx(12 / 7 * MODULUS_100_PSI[name] * PSI, rel=1e-12)
        assert mat.poisson_ratio == 0.5


def test_builtin_datasheet_values_as_printed():
    rows = {  # shore, scale, tensile psi, 100 % modulus psi, elongation %, specific gravity
        "dragon-skin-30": (30.0, "A", 500.0, 86.0, 364.0, 1.08),
        "ecoflex-00-50": (50.0, "00", 315.0, 12.0, 980.0, 1.07),
        "ecoflex-00-30": (30.0, "00", 200.0, 10.0, 900.0, 1.07),
    }
    for name, row in rows.items():
        sheet = get_material(name).datasheet
        assert sheet is not None
        got = (
            sheet.shore_hardness,
            sheet.shore_scale,
            sheet.tensile_strength_psi,
            sheet.modulus_100_psi,
            sheet.elongation_at_break_pct,
            sheet.specific_gravity,
        )
        assert got == row
        assert sheet.tensile_strength == pytest.approx(row[2] * PSI)
        assert "Smooth-On" in sheet.title


def test_builtin_ordering_of_hardness_modulus_radius_and_friction():
    ds, e50, e30 = (get_material(n) for n in BUILTIN)
    assert (ds.shore_scale, ds.shore_hardness) == ("A", 30.0)
    assert (e50.shore_scale, e50.shore_hardness) == ("00", 50.0)
    assert (e30.shore_scale, e30.shore_hardness) == ("00", 30.0)
    assert [m.hardness for m in (ds, e50, e30)] == ["Shore 30A", "Shore 00-50", "Shore 00-30"]
    # Shore 00-30 < 00-50 < 30A; the moduli follow, the radii and μ go the other way
    assert ds.youngs_modulus > e50.youngs_modulus > e30.youngs_modulus
    assert clearance_radius(ds) < clearance_radius(e50) < clearance_radius(e30)
    assert ds.friction_coefficient < e50.friction_coefficient < e30.friction_coefficient


def test_builtin_numbers():
    expect = {  # E [Pa], r [mm], μ at the defaults (regression values of the report)
        "dragon-skin-30": (1.0165e6, 2.295, 0.5373),
        "ecoflex-00-50": (1.4184e5, 4.424, 0.5960),
        "ecoflex-00-30": (1.1820e5, 4.702, 0.6834),
    }
    for name, (e, r_mm, mu) in expect.items():
        mat = get_material(name)
        assert mat.youngs_modulus == pytest.approx(e, rel=1e-3)
        assert 1e3 * clearance_radius(mat) == pytest.approx(r_mm, abs=1e-3)
        assert mat.friction_coefficient == pytest.approx(mu, abs=1e-4)


def test_every_builtin_number_has_a_source():
    for name in BUILTIN:
        mat = get_material(name)
        for key in ("shore_hardness", "youngs_modulus", "poisson_ratio", "friction_coefficient"):
            assert mat.sources[key], (name, key)
        fit_source = mat.sources["friction_coefficient"]
        assert fit_source.startswith("fitted to Table I (±32°/±38°/±42°)")
        assert "fit_friction_to_domain" in fit_source
        assert "psi" in mat.sources["youngs_modulus"]
        assert "incompressible" in mat.sources["poisson_ratio"]
    assert "'5000', a misprint of 00-50" in get_material("ecoflex-00-50").sources["shore_hardness"]
    assert "'3000', a misprint of 00-30" in get_material("ecoflex-00-30").sources["shore_hardness"]


def test_friction_angle():
    for name in BUILTIN:
        mat = get_material(name)
        assert math.tan(mat.friction_angle) == pytest.approx(mat.friction_coefficient, rel=1e-14)
        assert resolve_contact(mat).friction_angle == mat.friction_angle


# ---------------------------------------------------------------------------------------------
# The Table I fit
# ---------------------------------------------------------------------------------------------


def test_paper_tables():
    assert dict(mod.TABLE_I_THETA1_DOMAIN_DEG) == {
        "dragon-skin-30": (-32.0, 32.0),
        "ecoflex-00-50": (-38.0, 38.0),
        "ecoflex-00-30": (-42.0, 42.0),
    }
    assert dict(mod.TABLE_II_THETA1_DOMAIN_DEG) == {
        "dragon-skin-30": (-28.5, 28.0),
        "ecoflex-00-50": (-31.0, 32.3),
        "ecoflex-00-30": (-35.6, 35.0),
    }
    assert mod.PAPER_SPHERE_DIAMETER == SPHERE_D
    with pytest.raises(TypeError):
        mod.TABLE_I_THETA1_DOMAIN_DEG["x"] = (0.0, 0.0)  # type: ignore[index]


def test_stored_friction_recomputed_from_table_i():
    for name in BUILTIN:
        e = 12.0 / 7.0 * MODULUS_100_PSI[name] * PSI
        a = (9.0 * GRIP_F * TIP_R / (16.0 * e)) ** (1.0 / 3.0)  # E* = 4E/3 at ν = 1/2
        lam = math.radians(TABLE_I_HALF_WIDTH_DEG[name]) - math.atan(2.0 * a / SPHERE_D)
        assert abs(get_material(name).friction_coefficient - math.tan(lam)) < 1e-9


@SETTINGS
@given(mu=st.floats(0.05, 3.0), r=st.floats(0.0, 0.01), d=st.floats(0.02, 0.2))
def test_fit_inverts_the_main_domain_half_width(mu, r, d):
    half_width = math.atan(mu) + math.atan(2.0 * r / d)  # main domain ±(λ + γ0), model.md
    assume(half_width < math.pi / 2)  # the fit's domain: mu=2, r/d=1/4 gives exactly π/2 (refused)
    assert fit_friction_to_domain(half_width, r, d) == pytest.approx(mu, rel=1e-10)


def test_fit_with_point_contact_is_tan_of_half_width():
    assert fit_friction_to_domain(math.radians(30.0), 0.0, 0.07) == pytest.approx(1.0 / math.sqrt(3.0), rel=1e-14)


# ---------------------------------------------------------------------------------------------
# resolve_contact
# ---------------------------------------------------------------------------------------------


def test_resolve_contact_defaults_to_hertz():
    c = resolve_contact("ecoflex-00-30")
    assert isinstance(c, SoftContact)
    assert c.model == "hertz"
    assert c.material is get_material("ecoflex-00-30")
    assert c.clearance_radius == clearance_radius("ecoflex-00-30")
    assert c.friction_coefficient == c.material.friction_coefficient
    assert (c.fingertip_radius, c.grip_force) == (TIP_R, mod.DEFAULT_GRIP_FORCE)
    c2 = resolve_contact("ecoflex-00-30", fingertip_radius=0.02, grip_force=1.0)
    assert c2.clearance_radius == hertz_contact_radius(1.0, 0.02, c.material.youngs_modulus)


def test_resolve_contact_with_given_values():
    c = resolve_contact("dragon-skin-30", clearance_radius=0.0015, friction_coefficient=0.9)
    assert (c.model, c.clearance_radius, c.friction_coefficient) == ("given", 0.0015, 0.9)
    assert (c.fingertip_radius, c.grip_force) == (None, None)
    assert resolve_contact("dragon-skin-30", clearance_radius=0.0).clearance_radius == 0.0
    assert resolve_contact(c) is c


def test_material_with_fixed_radius():
    mat = Material("fixed-r", friction_coefficient=0.7, clearance_radius=0.002)
    c = resolve_contact(mat)
    assert (c.model, c.clearance_radius, c.friction_coefficient) == ("material", 0.002, 0.7)
    assert clearance_radius(mat) == 0.002
    assert resolve_contact(mat, clearance_radius=0.003).clearance_radius == 0.003
    with pytest.raises(InvalidInput, match="expected None with a fixed clearance_radius"):
        clearance_radius(mat, grip_force=1.0)


def test_user_material_works_like_a_builtin(user_material):
    assert get_material("test-silicone") is user_material
    assert get_material("Test Silicone") is user_material
    assert user_material in materials()
    assert materials()[:3] == tuple(get_material(n) for n in BUILTIN)
    c = resolve_contact("test-silicone")
    expect = (3.0 * GRIP_F * TIP_R / (4.0 * 300e3 / 0.75)) ** (1.0 / 3.0)
    assert c.clearance_radius == pytest.approx(expect, rel=1e-12)
    assert c.friction_coefficient == 0.8
    assert user_material.hardness == "Shore 10A"
    assert user_material.sources["friction_coefficient"] == "made up for a test"


# ---------------------------------------------------------------------------------------------
# Registry
# ---------------------------------------------------------------------------------------------


def test_get_material_names_and_passthrough():
    ds = get_material("dragon-skin-30")
    assert get_material("Dragon Skin 30") is ds
    assert get_material("DRAGON_SKIN_30") is ds
    assert get_material(ds) is ds
    loose = Material("not-registered", friction_coefficient=0.5, youngs_modulus=1e5)
    assert get_material(loose) is loose
    assert [m.name for m in materials()[:3]] == list(BUILTIN)


def test_unknown_material_lists_known_names():
    known = "dragon-skin-30, ecoflex-00-30, ecoflex-00-50"
    with pytest.raises(UnknownMaterial, match=known) as err:
        get_material("ecoflex-50")
    assert isinstance(err.value, KeyError) and isinstance(err.value, GraspoptError)
    assert err.value.name == "ecoflex-50"
    assert set(BUILTIN) <= set(err.value.known)
    with pytest.raises(UnknownMaterial, match="unknown material 'rubber'"):
        resolve_contact("rubber")
    with pytest.raises(InvalidInput, match="expected a material name .str. or a Material, got 42"):
        get_material(42)  # type: ignore[arg-type]


def test_register_duplicate_overwrite_and_unregister(user_material):
    other = dataclasses.replace(user_material, friction_coefficient=1.1)
    with pytest.raises(InvalidInput, match="'test-silicone' is already registered: expected"):
        register_material(other)
    assert register_material(other, overwrite=True) is other
    assert get_material("test-silicone") is other
    assert unregister_material("test-silicone") is other
    with pytest.raises(UnknownMaterial, match="unknown material 'test-silicone'"):
        get_material("test-silicone")
    with pytest.raises(UnknownMaterial):
        unregister_material("test-silicone")


def test_builtins_cannot_be_replaced_or_removed():
    clone = dataclasses.replace(get_material("ecoflex-00-30"), friction_coefficient=2.0)
    with pytest.raises(InvalidInput, match="built in and cannot be replaced: expected a new name"):
        register_material(clone, overwrite=True)
    with pytest.raises(InvalidInput, match="is built in: expected a user-registered one"):
        unregister_material("ecoflex-00-30")
    with pytest.raises(InvalidInput, match="expected a Material, got 'ecoflex-00-30'"):
        register_material("ecoflex-00-30")  # type: ignore[arg-type]
    assert get_material("ecoflex-00-30").friction_coefficient < 1.0


def test_materials_are_frozen_and_hashable():
    mat = get_material("dragon-skin-30")
    with pytest.raises(dataclasses.FrozenInstanceError):
        mat.friction_coefficient = 1.0  # type: ignore[misc]
    with pytest.raises(TypeError):
        mat.sources["friction_coefficient"] = "x"  # type: ignore[index]
    assert len({mat, get_material("dragon-skin-30"), get_material("ecoflex-00-30")}) == 2
    c = resolve_contact(mat)
    with pytest.raises(dataclasses.FrozenInstanceError):
        c.clearance_radius = 0.0  # type: ignore[misc]


# ---------------------------------------------------------------------------------------------
# Bad input
# ---------------------------------------------------------------------------------------------

NAN = float("nan")


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"friction_coefficient": 0.0}, r"friction_coefficient: expected a value > 0, got 0\.0"),
        ({"friction_coefficient": -0.3}, r"friction_coefficient: expected a value > 0, got -0\.3"),
        ({"friction_coefficient": NAN}, r"friction_coefficient: expected a finite number"),
        ({"friction_coefficient": "0.5"}, r"friction_coefficient: expected a real number"),
        ({"friction_coefficient": True}, r"friction_coefficient: expected a real number, got True"),
        ({"youngs_modulus": 0.0}, r"youngs_modulus: expected a value > 0 Pa, got 0\.0"),
        ({"youngs_modulus": math.inf}, r"youngs_modulus: expected a finite number, got inf"),
        ({"youngs_modulus": None}, r"expected youngs_modulus .* or a fixed clearance_radius"),
        ({"clearance_radius": -1e-3}, r"clearance_radius: expected a value >= 0 m, got -0\.001"),
        ({"clearance_radius": NAN}, r"clearance_radius: expected a finite number, got nan"),
        ({"poisson_ratio": 0.6}, r"poisson_ratio: expected -1 < ν <= 0\.5, got 0\.6"),
        ({"poisson_ratio": NAN}, r"poisson_ratio: expected a finite number, got nan"),
        ({"shore_hardness": 30.0}, r"shore_hardness / shore_scale: expected both or neither"),
        ({"shore_hardness": 30.0, "shore_scale": "B"}, r"shore_scale: expected one of"),
        ({"shore_hardness": 130.0, "shore_scale": "A"}, r"shore_hardness: expected 0\.\.100"),
        ({"name": "My Silicone"}, r"got 'My Silicone'; try 'my-silicone'"),
        ({"name": ""}, r"name: expected lowercase letters, digits and '-'"),
        ({"sources": ["a"]}, r"sources: expected a mapping"),
    ],
)
def test_bad_material(kwargs, match):
    args = {"name": "bad", "friction_coefficient": 0.5, "youngs_modulus": 1e5} | kwargs
    with pytest.raises(InvalidInput, match=match):
        Material(**args)


@pytest.mark.parametrize(
    ("args", "match"),
    [
        ((0.0, 0.01, 1e5), r"grip_force: expected a value > 0 N, got 0\.0"),
        ((-1.0, 0.01, 1e5), r"grip_force: expected a value > 0 N, got -1\.0"),
        ((NAN, 0.01, 1e5), r"grip_force: expected a finite number, got nan"),
        ((1.0, 0.0, 1e5), r"fingertip_radius: expected a value > 0 m, got 0\.0"),
        ((1.0, NAN, 1e5), r"fingertip_radius: expected a finite number, got nan"),
        ((1.0, 0.01, -1e5), r"youngs_modulus: expected a value > 0 Pa, got -100000\.0"),
        ((1.0, 0.01, 1e5, 0.7), r"poisson_ratio: expected -1 < ν <= 0\.5, got 0\.7"),
        ((1e3, 0.01, 1e5), r"expected grip_force < 17\.78 N for this fingertip, got 1000 N"),
    ],
)
def test_bad_hertz_input(args, match):
    with pytest.raises(InvalidInput, match=match):
        hertz_contact_radius(*args)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"grip_force": 0.0}, r"grip_force: expected a value > 0 N, got 0\.0"),
        ({"grip_force": NAN}, r"grip_force: expected a finite number, got nan"),
        ({"fingertip_radius": -0.01}, r"fingertip_radius: expected a value > 0 m, got -0\.01"),
        ({"clearance_radius": -0.001}, r"clearance_radius: expected a value >= 0 m, got -0\.001"),
        ({"clearance_radius": NAN}, r"clearance_radius: expected a finite number, got nan"),
        ({"friction_coefficient": 0.0}, r"friction_coefficient: expected a value > 0, got 0\.0"),
        ({"friction_coefficient": NAN}, r"friction_coefficient: expected a finite number, got nan"),
        (
            {"clearance_radius": 0.001, "grip_force": 2.0},
            r"fingertip_radius / grip_force: expected None with a given clearance_radius",
        ),
    ],
)
def test_bad_resolve_contact_input(kwargs, match):
    with pytest.raises(InvalidInput, match=match):
        resolve_contact("dragon-skin-30", **kwargs)


def test_bad_soft_contact():
    mat = get_material("dragon-skin-30")
    with pytest.raises(InvalidInput, match=r"friction_coefficient: expected a value > 0, got -1"):
        SoftContact(mat, 0.001, -1.0)
    with pytest.raises(InvalidInput, match=r"clearance_radius: expected a value >= 0 m, got -1"):
        SoftContact(mat, -1.0, 0.5)
    with pytest.raises(InvalidInput, match=r"model: expected one of"):
        SoftContact(mat, 0.001, 0.5, model="guess")
    with pytest.raises(InvalidInput, match=r"material: expected a Material, got 'dragon-skin-30'"):
        SoftContact("dragon-skin-30", 0.001, 0.5)  # type: ignore[arg-type]
    contact = resolve_contact(mat)
    with pytest.raises(InvalidInput, match="expected a material name or Material when overriding"):
        resolve_contact(contact, friction_coefficient=0.9)


@pytest.mark.parametrize(
    ("args", "match"),
    [
        ((0.0, 0.001, 0.07), r"half_width_rad: expected 0 < w < π/2 rad, got 0\.0"),
        ((math.pi / 2, 0.001, 0.07), r"half_width_rad: expected 0 < w < π/2 rad"),
        ((NAN, 0.001, 0.07), r"half_width_rad: expected a finite number, got nan"),
        ((0.5, -0.001, 0.07), r"clearance_radius: expected a value >= 0 m, got -0\.001"),
        ((0.5, 0.001, 0.0), r"contact_distance: expected a value > 0 m, got 0\.0"),
        ((0.05, 0.005, 0.07), r"expected a half-width > γ0 = atan\(2r/d\) = 0\.14"),
    ],
)
def test_bad_fit_input(args, match):
    with pytest.raises(InvalidInput, match=match):
        fit_friction_to_domain(*args)


def test_bad_modulus_100():
    with pytest.raises(InvalidInput, match=r"modulus_100: expected a value > 0 Pa, got 0\.0"):
        neo_hookean_youngs_modulus(0.0)
