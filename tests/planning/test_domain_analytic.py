"""The analytic θ1 domain at the paper's start, against the closed forms of model.md."""

from __future__ import annotations

import math

import numpy as np
import pytest

from graspopt.contact.materials import TABLE_I_THETA1_DOMAIN_DEG, Material, get_material, resolve_contact
from graspopt.errors import InvalidInput, UnknownMaterial, UnsupportedFingerStructure
from graspopt.model.hand import load_hand
from graspopt.model.objects import Sphere
from graspopt.planning.domain import analytic_domain, paper_half_widths
from graspopt.planning.start import initial_grasp

from helpers import MATERIALS


def expected(grasp, material) -> tuple[float, float, float]:
    """(λ, γ0, d): λ = atan μ, γ0 = atan(2r/d), d the distance between the contacts by FK."""
    contact = resolve_contact(material)
    d = float(np.linalg.norm(grasp.contacts["A"] - grasp.contacts["B"]))
    return math.atan(contact.friction_coefficient), math.atan(2.0 * contact.clearance_radius / d), d


@pytest.mark.parametrize("obj", ["sphere", "cube"])
@pytest.mark.parametrize("material", MATERIALS)
@pytest.mark.parametrize("finger", ["A", "B"])
def test_paper_start_closed_forms(hand, starts, obj, material, finger) -> None:
    g = starts[obj]
    lam, g0, d = expected(g, material)
    assert d == pytest.approx(0.070, abs=1e-12)
    dom = analytic_domain(hand, g, material, finger)
    assert dom.finger == finger and dom.method == "analytic"
    assert dom.friction_angle == pytest.approx(lam, abs=1e-15)
    np.testing.assert_allclose(dom.sub, (-(lam - g0), lam - g0), atol=1e-12)
    np.testing.assert_allclose(dom.main, (-(lam + g0), lam + g0), atol=1e-12)
    # the 16 lines' γ take the three values {−γ0, 0, +γ0} (model.md)
    np.testing.assert_allclose(sorted(set(np.round(dom.gammas, 12))), [-g0, 0.0, g0], atol=1e-12)
    assert len(dom.gammas) == 16
    np.testing.assert_allclose(paper_half_widths(resolve_contact(material), d), (lam - g0, lam + g0), atol=1e-15)


def test_main_domain_reproduces_table_i_where_mu_was_fitted(hand, starts) -> None:
    """μ was fitted to Table I at d = 70 mm (materials.py), so main must give Table I back."""
    for m in MATERIALS:
        dom = analytic_domain(hand, starts["sphere"], m, "A")
        np.testing.assert_allclose(np.degrees(dom.main), TABLE_I_THETA1_DOMAIN_DEG[m], atol=1e-9)


def test_domains_widen_with_softness(hand, starts) -> None:
    by_softness = sorted(MATERIALS, key=lambda m: -get_material(m).youngs_modulus)  # hardest first
    assert by_softness == ["dragon-skin-30", "ecoflex-00-50", "ecoflex-00-30"]
    mains = [analytic_domain(hand, starts["sphere"], m, "A").main[1] for m in by_softness]
    assert mains[0] < mains[1] < mains[2]
    # The sub domain need not widen: sub = main − 2γ0, and γ0 grows with softness
    # (Dragon Skin 30 32 − 2·3.8 ≈ 24.5° > Ecoflex 00-50 38 − 2·7.2 ≈ 23.6°).
    for m in MATERIALS:  # softness (r) widens main beyond λ and narrows sub below it
        dom = analytic_domain(hand, starts["sphere"], m, "A")
        assert dom.sub[1] < dom.friction_angle < dom.main[1]


def test_zero_clearance_collapses_sub_and_main_to_lambda(hand, starts) -> None:
    rigid = Material(name="rigid-test", friction_coefficient=0.6, clearance_radius=0.0)
    lam = math.atan(0.6)
    for f in ("A", "B"):
        dom = analytic_domain(hand, starts["cube"], rigid, f)
        np.testing.assert_allclose(dom.sub, (-lam, lam), atol=1e-12)
        np.testing.assert_allclose(dom.main, (-lam, lam), atol=1e-12)
        np.testing.assert_allclose(dom.gammas, 0.0, atol=1e-12)


def test_only_holding_lines_count(hand, starts) -> None:
    """With γ0 > λ the off-centre lines leave the cone and only the γ = 0 lines remain: ±λ."""
    lam = math.radians(20.0)
    big = Material(name="wide-pad-test", friction_coefficient=math.tan(lam), clearance_radius=0.020)
    g0 = math.atan(2 * 0.020 / 0.070)
    assert g0 > lam
    dom = analytic_domain(hand, starts["sphere"], big, "A")
    np.testing.assert_allclose(dom.gammas, 0.0, atol=1e-12)
    np.testing.assert_allclose(dom.sub, (-lam, lam), atol=1e-12)
    np.testing.assert_allclose(dom.main, (-lam, lam), atol=1e-12)


def test_contains_returns_python_bools(hand, starts) -> None:
    dom = analytic_domain(hand, starts["sphere"], "dragon-skin-30", "A")
    lo, hi = dom.sub
    for x in (np.float64(0.0), 0.0, np.float64(hi + 1e-6)):
        assert type(dom.sub_contains(x)) is bool and type(dom.main_contains(x)) is bool
    assert dom.sub_contains(np.float64(hi)) and not dom.sub_contains(np.float64(hi + 1e-9))
    assert dom.main_contains(dom.main[0]) and not dom.main_contains(dom.main[0] - 1e-9)
    assert dom.main_contains(hi + 1e-6) and lo < 0


def test_bad_inputs(hand, starts) -> None:
    g = starts["sphere"]
    with pytest.raises(UnknownMaterial, match=r"unknown material 'granite'"):
        analytic_domain(hand, g, "granite", "A")
    with pytest.raises(KeyError, match=r"finger 'C' not found; available: A, B"):
        analytic_domain(hand, g, "dragon-skin-30", "C")
    alone = initial_grasp(hand, g.obj, q=g.q, fingers=("A",))
    with pytest.raises(InvalidInput, match=r"finger 'A': the θ1 domain needs a second grasping finger"):
        analytic_domain(hand, alone, "dragon-skin-30", "A")


def test_thumb_has_no_analytic_domain() -> None:
    allegro = load_hand("allegro-right")
    q = allegro.neutral()
    c = allegro.contact_points(q)
    obj = Sphere(diameter=float(np.linalg.norm(c["index"] - c["thumb"])), com=0.5 * (c["index"] + c["thumb"]))
    g = initial_grasp(allegro, obj, q=q, fingers=("index", "thumb"))
    with pytest.raises(UnsupportedFingerStructure, match=r"finger 'thumb'"):
        analytic_domain(allegro, g, "dragon-skin-30", "thumb")
