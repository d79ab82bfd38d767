"""The code base passes ruff (pyproject.toml's rules: pyflakes, bugbear, docstrings, ...)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from helpers import REPO


def test_ruff_finds_nothing() -> None:
    pytest.importorskip("ruff")  # the 'test' extra installs it
    done = subprocess.run(
        [sys.executable, "-m", "ruff", "check", "src", "tests", "studies"],
        cwd=REPO,
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stdout + done.stderr
