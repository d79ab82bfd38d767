"""Smoke runs of the n-finger equilibrium studies (issue 11) at small sizes."""

from __future__ import annotations

import json

import pytest
from test_studies import run_study


def test_bench_wrench_prints_every_case(capsys) -> None:  # noqa: ANN001
    code, out = run_study(
        "bench_wrench.py",
        [
            "--n",
            "200",
            "--n-many",
            "1",
            "--n-reference",
            "1",
            "--repeat",
            "1",
            "--plan-steps",
            "1",
            "--first-call",
            "none",
            "--json",
        ],
        capsys,
    )
    res = json.loads(out.strip().splitlines()[-1])
    assert code == 0
    for case in ("sixteen_lines", "n2", "n2_gravity", "n3", "n3_gravity", "n4", "n4_gravity", "n4_gravity_highs"):
        assert res[f"us_per_grasp_{case}"] > 0
    assert res["holds_fraction_n2"] == res["holds_fraction_sixteen_lines"]  # near the start, pads face
    assert res["pivots_per_grasp_n4"] > 0 and res["lps_per_grasp_n4"] > 0


def test_fig9_gravity_table(tmp_path, capsys) -> None:  # noqa: ANN001
    pytest.importorskip("mujoco")
    code, out = run_study("sim_fig9_gravity.py", ["--out", str(tmp_path)], capsys)
    assert code == 0 and (tmp_path / "sim_fig9_gravity.csv").exists()
    assert "ecoflex-00-30" in out and "mean |error|" in out


def test_wrench_engines_compares_every_case(capsys) -> None:  # noqa: ANN001
    code, out = run_study("wrench_engines.py", ["--n", "1", "--n-reference", "1", "--json"], capsys)
    rows = json.loads(out.strip().splitlines()[-1])
    assert code == 0 and len(rows) == 6
    assert all(r["verdicts_differ"] == 0 and r["max_margin_difference_rad"] < 1e-8 for r in rows)
