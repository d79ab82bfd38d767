"""The Figure 7 study (studies/fig7_equilibrium_vs_phi.py) held to model.md's derivation.

In the symmetric bend each pad normal tilts by φ/2 from the line between the contacts, and a
corner line that tilts towards one normal tilts away from the other: the best line's margin is
λ − φ/2 and the grasp is lost at φ = 2λ whatever r. These tests run the study's own functions
(small grids, fast); the smoke tests run both studies' command lines (tiny sizes).
"""

from __future__ import annotations

import csv
import importlib.util
import json
import math
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from graspopt import InvalidInput, Material, resolve_contact
from graspopt.contact.materials import get_material

from helpers import MATERIALS

STUDIES = Path(__file__).resolve().parents[1] / "studies"


def load_study(name: str) -> ModuleType:
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, STUDIES / f"{name}.py")
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module  # dataclasses look their module up
        spec.loader.exec_module(module)
    return sys.modules[name]


@pytest.fixture(scope="module")
def fig7() -> ModuleType:
    return load_study("fig7_equilibrium_vs_phi")


@pytest.fixture(scope="module")
def setup(fig7: ModuleType):  # noqa: ANN201
    return fig7.setup()


PHI = np.radians(np.arange(0.0, 141.0, 5.0))


def test_the_bend_is_the_stated_motion(fig7: ModuleType, setup) -> None:  # noqa: ANN001
    """θ3 of both fingers += φ/2, nothing else; the distal links (Pinocchio) meet at φ."""
    hand = setup.hand
    q = fig7.bent(setup, PHI)
    changed = np.flatnonzero(np.any(q != setup.start, axis=0))
    assert [hand.joint_names[i] for i in changed] == ["A_joint3", "B_joint3"]
    np.testing.assert_allclose(q[:, list(setup.middle)] - setup.start[list(setup.middle)], 0.5 * PHI[:, None] * [1, 1])
    for k, phi in enumerate(PHI):
        da, db = (hand.distal_direction(f, q[k]) for f in "AB")
        assert math.acos(float(np.clip(da @ db, -1, 1))) == pytest.approx(phi, abs=1e-7)
        ca, cb = (hand.contact_points(q[k])[f] for f in "AB")
        u = (cb - ca) / np.linalg.norm(cb - ca)
        for f in "AB":  # each pad normal tilts by φ/2 from the line between the contacts
            n = hand.pad_normal(f, q[k])
            assert math.acos(float(np.clip(abs(u @ n), 0, 1))) == pytest.approx(phi / 2, abs=1e-7)


@pytest.mark.parametrize("name", MATERIALS)
def test_margin_is_lambda_minus_half_phi(fig7: ModuleType, setup, name: str) -> None:  # noqa: ANN001
    sw = fig7.sweep(setup, name, PHI)
    lam = resolve_contact(name).friction_angle
    np.testing.assert_allclose(sw.margin, lam - PHI / 2, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(sw.holds, PHI <= 2 * lam)
    assert sw.holds[0] and not sw.holds[-1]


@pytest.mark.parametrize("name", MATERIALS)
def test_loss_angle_is_two_lambda(fig7: ModuleType, setup, name: str) -> None:  # noqa: ANN001
    tol = math.radians(0.01)
    loss = fig7.loss_angle(setup, name, tol)
    lam = resolve_contact(name).friction_angle
    lo, hi = loss.bracket
    assert hi - lo <= tol
    assert lo <= 2 * lam <= hi
    assert abs(loss.phi - 2 * lam) <= tol / 2


@pytest.mark.parametrize("r", [0.0, 0.001, 0.008])
def test_loss_angle_does_not_depend_on_r(fig7: ModuleType, setup, r: float) -> None:  # noqa: ANN001
    mu = get_material("ecoflex-00-50").friction_coefficient
    tol = math.radians(0.01)
    loss = fig7.loss_angle(setup, Material(name="same-mu", friction_coefficient=mu, clearance_radius=r), tol)
    assert abs(loss.phi - 2 * math.atan(mu)) <= tol / 2
    sw = fig7.sweep(setup, Material(name="same-mu", friction_coefficient=mu, clearance_radius=r), PHI)
    np.testing.assert_allclose(sw.margin, math.atan(mu) - PHI / 2, rtol=0, atol=1e-12)


def test_no_loss_to_find_is_refused(fig7: ModuleType, setup) -> None:  # noqa: ANN001
    slippery = Material(name="slippery", friction_coefficient=0.01, clearance_radius=0.0)
    with pytest.raises(InvalidInput, match=r"slippery: expected the grasp to hold at φ = 0 and fail at φ = 10°"):
        fig7.loss_angle(
            setup,
            Material(name="slippery", friction_coefficient=5.0, clearance_radius=0.0),
            1e-4,
            hi=math.radians(10.0),
        )
    assert fig7.loss_angle(setup, slippery, 1e-4).phi == pytest.approx(2 * math.atan(0.01), abs=1e-4)


def test_study_command_line_softer_loses_later(fig7: ModuleType, tmp_path: Path, capsys) -> None:  # noqa: ANN001
    """The study's own output: CSVs, figure, loss angles = 2λ and the paper's ordering claim."""
    assert fig7.main(["--out", str(tmp_path), "--step", "10", "--json"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    res = json.loads(lines[-1])
    assert res["hardest_to_softest"] == list(MATERIALS)
    assert res["softer_loses_later"] is True
    angles = [res["materials"][m]["loss_angle_deg"] for m in MATERIALS]
    assert angles == sorted(angles) and len(set(angles)) == 3
    for m in MATERIALS:
        entry = res["materials"][m]
        assert entry["loss_angle_deg"] == pytest.approx(entry["expected_two_lambda_deg"], abs=0.005)
        shown = get_material(m).display_name
        assert any(shown in line and f"φ = {entry['loss_angle_deg']:.2f}°" in line for line in lines[:-1])
        with (tmp_path / f"fig7_{m}.csv").open() as fh:
            rows = list(csv.DictReader(fh))
        assert {"material", "phi_deg", "holds", "margin_rad"} <= set(rows[0])
        assert [float(r["phi_deg"]) for r in rows] == pytest.approx(list(np.arange(0.0, 141.0, 10.0)))
        assert all(r["material"] == m for r in rows)
        lam = math.radians(entry["friction_angle_deg"])
        for r in rows:
            phi = math.radians(float(r["phi_deg"]))
            assert float(r["margin_rad"]) == pytest.approx(lam - phi / 2, abs=1e-12)
            assert r["holds"] == ("1" if phi <= 2 * lam else "0")
    png = tmp_path / "fig7_equilibrium_vs_phi.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bench_smoke(capsys) -> None:  # noqa: ANN001
    bench = load_study("bench_equilibrium")
    assert bench.main(["--n", "300", "--repeat", "1", "--baseline-n", "20", "--first-call", "warm", "--json"]) == 0
    res = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    for key in (
        "us_per_grasp_with_fk",
        "us_per_grasp_without_fk",
        "us_per_grasp_contact_frames",
        "us_per_grasp_baseline_pinocchio_loop",
        "single_call_us",
        "us_per_grasp_with_fk_one_thread",
        "us_per_grasp_with_fk_kernel_threads",
    ):
        assert res[key] > 0.0
    assert res["threads"] >= 1
    assert res["n"] == 300 and res["baseline_n"] == 20
    assert res["baseline_agrees"] is True
    # issue 12: the fresh interpreter's first batch call (numba: import, cache load) is printed
    assert res["first_call_s"] > 0.0
    assert res["baseline_max_margin_difference_rad"] < 1e-12
