"""docs/model.md stays current: every module and file it names exists; the README links it."""

from __future__ import annotations

import importlib
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_model_md_names_only_modules_and_files_that_exist() -> None:
    text = (ROOT / "docs" / "model.md").read_text()
    modules = sorted(set(re.findall(r"`(graspopt(?:\.\w+)+)", text)))
    files = sorted(set(re.findall(r"`((?:studies|src)/[\w/.-]+)`", text)))
    assert len(modules) >= 15 and len(files) >= 5
    for name in modules:
        importlib.import_module(name)
    assert [f for f in files if not (ROOT / f).is_file()] == []


def test_readme_links_the_model_inside_the_repository() -> None:
    readme = (ROOT / "README.md").read_text()
    assert "(docs/model.md)" in readme and "../shared" not in readme
