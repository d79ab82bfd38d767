"""`graspopt domain` on any hand: a synthesised grasp, both methods per finger, labelled."""

from __future__ import annotations

import json

import numpy as np

import graspopt as go
from graspopt.interface.cli import main


def run(capsys, *argv: str) -> tuple[int, str, str]:  # noqa: ANN001
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_domain_of_a_synthesised_allegro_grasp(capsys, allegro) -> None:  # noqa: ANN001
    args = ("domain", "--hand", "allegro-right", "--object", "sphere:60", "--fingers", "thumb", "middle")
    code, out, err = run(capsys, *args, "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data["fingers"] == ["thumb", "middle"] and set(data["domains"]) == {"thumb", "middle"}
    # the printed grasp is the one the domains belong to: recompute both from it
    grasp = go.initial_grasp(
        allegro, go.Sphere(diameter=0.060).moved_to(data["com"]), q=data["q"], fingers=("thumb", "middle")
    )
    a = go.analytic_domain(allegro, grasp, "ecoflex-00-30", "middle")
    mid = data["domains"]["middle"]
    assert mid["partner"] == "thumb" and mid["analytic"]["applicable"] is a.applicable is False
    np.testing.assert_allclose(mid["analytic"]["main"], a.main, atol=1e-12)
    assert data["finger"] == "middle" and data["analytic"]["main"] == mid["analytic"]["main"]
    assert data["domains"]["thumb"]["analytic"] is None  # not of the paper's structure
    for d in data["domains"].values():
        lo, hi = d["continuation"]["main"]
        assert lo < 0.0 < hi and len(d["continuation"]["ends"]) == 2
    assert data["continuation"] == mid["continuation"]["main"]
    given = ("--q", *(f"{v:.17g}" for v in np.degrees(data["q"])), "--com", *(f"{v:.17g}" for v in 1e3 * grasp.com))
    code, text, _ = run(capsys, *args, "--method", "analytic", *given)  # the same grasp, not re-synthesised
    assert code == 0 and "finger middle, ecoflex-00-30: analytic n/a (its premises fail: normal tilt" in text
    assert "finger thumb, ecoflex-00-30: analytic n/a (not a finger of the paper's structure)" in text
    assert "continuation sub" not in text and "analytic: the paper's formula" in text
