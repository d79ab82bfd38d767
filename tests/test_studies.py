"""Smoke runs of the planner-side studies at small sizes, so that none can rot."""

from __future__ import annotations

import json
import math
import runpy
import sys
from pathlib import Path

import pytest

STUDIES = Path(__file__).resolve().parents[1] / "studies"


def run_study(name: str, args: list[str], capsys) -> tuple[int, str]:  # noqa: ANN001
    argv = sys.argv
    sys.argv = [name, *args]
    try:
        with pytest.raises(SystemExit) as done:
            runpy.run_path(str(STUDIES / name), run_name="__main__")
    finally:
        sys.argv = argv
    return int(done.value.code or 0), capsys.readouterr().out


def test_fig10_tasks_meets_the_targets(tmp_path, capsys) -> None:
    code, out = run_study(
        "fig10_tasks.py",
        ["--out", str(tmp_path), "--task", "c", "--object", "cube", "--material", "ecoflex-00-30", "--json"],
        capsys,
    )
    summary = json.loads(out.strip().splitlines()[-1])
    assert code == 0 and summary["ok"] == summary["n"] == 1
    assert summary["max_translation_error_m"] <= 1e-9 and summary["max_rotation_error_rad"] <= 1e-9
    assert (tmp_path / "table3.md").exists() and (tmp_path / "table3.csv").exists()
    assert (tmp_path / "task_c_cube_ecoflex-00-30.png").stat().st_size > 0


def test_table1_reports_both_methods(tmp_path, capsys) -> None:
    code, out = run_study(
        "table1_theta1_domain.py",
        ["--out", str(tmp_path), "--material", "dragon-skin-30", "--tolerance", "0.1", "--no-calibration", "--json"],
        capsys,
    )
    rows = json.loads(out.strip().splitlines()[-1])["rows"]
    assert code == 0 and len(rows) == 1
    r = rows[0]
    assert r["analytic_main_deg"] == pytest.approx([-32.0, 32.0], abs=1e-9)  # mu fitted to Table I
    assert 0 < r["continuation_main_deg"][1] < r["analytic_main_deg"][1]
    assert (tmp_path / "table1.md").read_text().count("dragon-skin-30") >= 1


def test_bench_plan_prints_its_figures(capsys) -> None:
    args = ["--repeat", "1", "--boundaries", "1", "--first-call", "warm", "--json"]
    code, out = run_study("bench_plan.py", args, capsys)
    summary = json.loads(out.strip().splitlines()[-1])
    assert code == 0 and summary["tasks_all_ok_closed_form"] and summary["tasks_all_ok_casadi"]
    for key in ("tasks_closed_form_s", "tasks_casadi_s", "tasks_casadi_ipopt_s", "continuation_boundary_ms"):
        assert summary[key] > 0
    for key in ("plan_step_closed_form_us", "plan_step_casadi_us", "plan_step_casadi_ipopt_us"):  # differences
        assert math.isfinite(summary[key]), key
    assert summary["step_fk_us"] > 0 and summary["step_equilibrium_us"] > 0
    assert 0 < summary["step_kernel_us"] < summary["step_compiled_us"]
    assert summary["step_kernel_first_call_s"] > 0 and summary["numba_import_s"] > 0


@pytest.mark.parametrize(
    ("name", "args"),
    [
        ("sim_table3_tasks.py", ["--no-pictures", "--trials", "1", "--servo-std", "0.5", "--tasks", "a"]),
        ("sim_table2_theta1.py", ["--trials", "1", "--material", "ecoflex-00-30"]),
        ("sim_fig9_phi.py", []),
    ],
)
def test_mujoco_studies_run(tmp_path, capsys, name, args) -> None:
    pytest.importorskip("mujoco")
    code, out = run_study(name, ["--out", str(tmp_path), *args], capsys)
    assert code == 0
    assert list(tmp_path.glob("*.csv")), f"{name} wrote no CSV"
    assert "ecoflex-00-30" in out


def test_calibration_protocol_holds_out_and_passes(tmp_path, capsys) -> None:
    code, out = run_study(
        "calibration.py",
        [
            "--out",
            str(tmp_path),
            "--protocol",
            "table1+one-table2",
            "--tolerance",
            "0.1",
            "--resolution",
            "2",
            "--json",
        ],
        capsys,
    )
    summary = json.loads(out.strip().splitlines()[-1])
    (r,) = summary["protocols"]
    roles = {(p["quantity"], p["material"]): p["role"] for p in r["predictions"]}
    assert roles[("Table II", "ecoflex-00-50")] == "fitted" and roles[("Table II", "dragon-skin-30")] == "held-out"
    assert code == 0 and r["passed"] and r["max_abs_held_out_error_deg"] <= r["criterion"]["tolerance_deg"]
    assert summary["prototype_base_radius_mm"] == 75.0 and 40 < summary["calibrated_hand"]["base_radius_mm"] < 50
    assert "predicted (error)" in (tmp_path / "calibration.md").read_text()


def test_fig11_stamp_reports_area_and_classes(tmp_path, capsys) -> None:
    pytest.importorskip("mujoco")
    code, out = run_study(
        "sim_fig11_stamp.py",
        ["--out", str(tmp_path), "--trials", "0", "--task", "a", "--object", "sphere", "--json"],
        capsys,
    )
    summary = json.loads(out.strip().splitlines()[-1])
    assert code == 0 and summary["softer_larger_area"] == {"sphere": True}
    assert set(summary["nominal_classes"].values()) == {"held"}
    assert (tmp_path / "sim_fig11_stamp.png").stat().st_size > 0


def test_fig7_variants_show_where_r_matters(tmp_path, capsys) -> None:
    code, out = run_study(
        "fig7_variants.py", ["--out", str(tmp_path), "--material", "ecoflex-00-30", "--no-mujoco", "--json"], capsys
    )
    (r,) = json.loads(out.strip().splitlines()[-1])["rows"]
    assert code == 0
    for kind in ("paper", "consistent", "consistent-asymmetric"):  # symmetric about the normals: 2λ, r or not
        assert r[f"{kind}_deg"] == pytest.approx(r["two_lambda_deg"], abs=0.02)
    assert r["asymmetric_deg"] > r["asymmetric_r0_deg"] + 1.0  # the clearance widens the asymmetric sweep
    assert r["consistent_penetration_mm"] == 0.0 and r["paper_plane_overlap_mm"] > 10.0
    assert (tmp_path / "fig7_variants.png").stat().st_size > 0


def test_sim_agreement_counts_both_ways(capsys) -> None:
    pytest.importorskip("mujoco")
    args = ["--n", "6", "--material", "dragon-skin-30", "--pad", "capsule", "slide", "--json"]
    code, out = run_study("sim_agreement.py", args, capsys)
    summary = json.loads(out.strip().splitlines()[-1])
    assert set(summary["pads"]) == {"capsule", "slide"} and summary["pad"] == "capsule"
    assert summary["pads"]["slide"]["materials"]["all"]["n"] == 6
    assert "| slide | dragon-skin-30 | 6 |" in out  # the README's table, printed
    s = summary["materials"]["all"]
    assert code == 0 and s["n"] == 6
    assert s["holds_stayed"] + s["holds_escaped"] + s["fails_stayed"] + s["fails_escaped"] == 6
    assert s["holds_stayed"] > 0 and s["fails_escaped"] > 0  # both outcomes drawn (seeds 50000..50005)


def test_any_hand_study_smoke(capsys) -> None:
    """One hand, two motions: the study runs, checks its plans by FK and prints JSON."""
    code, out = run_study("any_hand.py", ["--hands", "prototype", "--motions", "2", "--json"], capsys)
    assert code == 0
    data = json.loads(out)
    (row,) = data["hands"]
    assert row["synthesis"]["ok"] and len(row["motions"]) == 2
    assert all(m["completes"] and m["max_contact_error"] <= 1e-6 for m in row["motions"])
    assert data["overall_completion_rate"] == 1.0
    assert all(m["stopped_because"] is None for m in row["motions"])


def test_any_hand_study_names_an_impossible_motion(capsys) -> None:
    """Planar three-joint fingers: +x completes, +y (out of the fingers' plane) is impossible by name."""
    code, out = run_study("any_hand.py", ["--hands", "gen-3-joint", "--motions", "3", "--json"], capsys)
    assert code == 0
    (row,) = json.loads(out)["hands"]
    by = {m["motion"]: m for m in row["motions"]}
    assert by["+x 5 mm"]["completes"] and by["+x 5 mm"]["stopped_because"] is None
    assert not by["+y 5 mm"]["completes"] and by["+y 5 mm"]["stopped_because"] == "impossible-motion"
    # the structural count: +x and -x possible, +y proved impossible (the raw rate stays beside it)
    assert [m["structurally_possible"] for m in row["motions"]] == [True, True, False]
    assert by["+y 5 mm"]["blocked_fingers"] and row["structurally_possible"] == 2
    assert row["completion_rate"] == pytest.approx(2 / 3) and row["completion_rate_of_possible"] == 1.0


def test_any_hand_study_plans_a_set_whose_pairs_do_not_hold(capsys) -> None:
    """The TriFinger tripod: no pair holds on its own; its first motion completes (the n-finger step)."""
    code, out = run_study("any_hand.py", ["--hands", "trifinger-tripod", "--motions", "1", "--json"], capsys)
    assert code == 0
    (row,) = json.loads(out)["hands"]
    assert row["synthesis"]["confirmed"] and row["synthesis"]["best_pair_margin"] < 0.0
    assert row["motions"][0]["completes"] and row["motions"][0]["max_contact_error"] <= 1e-6


def test_bench_synthesis_sets_smoke(capsys) -> None:
    """One three-finger case: cold and warm timings beside the pair baseline, and a confirmed grasp."""
    code, out = run_study("bench_synthesis_sets.py", ["--cases", "thumb-three-tripod", "--json"], capsys)
    assert code == 0
    data = json.loads(out)
    row = data["cases"]["thumb-three-tripod"]
    assert row["warm"]["confirmed"] and row["warm"]["cpu_s"] > 0 and data["baseline_pair"]["cold"]["wall_s"] > 0


def test_allegro_sweeps_smoke(tmp_path, capsys) -> None:  # noqa: ANN001
    """The generated hand and the Allegro tripod in MuJoCo, one sweep each, against the n-finger model."""
    pytest.importorskip("mujoco")
    code, out = run_study("allegro_sweeps.py", ["--quick", "--json", "--out", str(tmp_path)], capsys)
    res = json.loads(out.strip().splitlines()[-1])
    assert code == 0 and (tmp_path / "allegro_sweeps.csv").exists()
    assert [r["hand"] for r in res["rows"]] == ["generated 3-finger", "Allegro tripod"]
    tripod = res["grasps"]["tripod"]
    assert tripod["settles"] and tripod["residual_m"] <= 1e-9 and tripod["margin_no_load_rad"] > 0
    for row in res["rows"]:  # both drop in MuJoCo; the model loses on the way, or holds to the drop
        assert row["mujoco_dropped"] and not row["mujoco_settle_dropped"] and row["steps"] > 10
        assert row["model_loss_rad"] is None or 0 < row["model_loss_rad"] <= row["mujoco_drop_rad"]
    assert res["rows"][1]["model_loss_rad"] is not None  # the Allegro tripod's index joint 2: lost before
    assert "| Allegro tripod" in out and "mean |error|" in out


def test_bench_synthesis_smoke(capsys) -> None:
    """One quick hand, this package beside HEAD's (studies/old_code.py): the same grasp, both timed."""
    code, out = run_study("bench_synthesis.py", ["--hands", "gen-wrist", "--old", "HEAD", "--json"], capsys)
    assert code == 0
    row = json.loads(out)["hands"]["gen-wrist"]
    assert row["new"]["cpu_s"] > 0 and row["old"]["cpu_s"] > 0 and row["same_grasp"]
    assert row["new"]["fingers"] == ["A", "B"] and row["new"]["room_mm"] == 5.0


def test_domains_any_hand_smoke(capsys) -> None:  # noqa: ANN001
    """The paper's start and a synthesised prototype grasp: both methods per finger, premises met,
    the continuation inside the formula's domain (see tests/planning/test_domain_premise.py)."""
    code, out = run_study("domains_any_hand.py", ["--quick", "--json"], capsys)
    res = json.loads(out)
    assert code == 0 and [(r["hand"], r["finger"]) for r in res["rows"]] == [
        ("prototype", "A"),
        ("prototype", "B"),
        ("prototype-synth", "A"),
        ("prototype-synth", "B"),
    ]
    start = res["rows"][0]
    assert start["analytic"]["main"] == pytest.approx([-math.radians(42.0), math.radians(42.0)], abs=5e-5)
    for r in res["rows"]:
        a, c = r["analytic"], r["continuation"]
        assert a["applicable"] and a["main"][0] <= c["main"][0] < 0.0 < c["main"][1] <= a["main"][1]
        assert [e["reason"] for e in c["ends"]] == ["equilibrium", "equilibrium"]


def test_cmp_equilibrium_old_smoke(capsys) -> None:  # noqa: ANN001
    """Two fingers' equilibrium of this package against HEAD's, four hands: no bit differs."""
    code, out = run_study("cmp_equilibrium_old.py", ["--old", "HEAD", "--n", "64", "--single", "3", "--json"], capsys)
    res = json.loads(out.strip().splitlines()[-1])
    assert code == 0 and res["differ"] == 0 and len(res["rows"]) == 4
    assert all(r["errors"][0].startswith("InvalidInput: q: expected finite values") for r in res["rows"])
