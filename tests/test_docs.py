"""docs/model.md and the README stay current: every module and file they name exists; the README links the model."""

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


def _named_python_files(text: str) -> list[str]:
    """The ``.py`` paths a Markdown text names in backticks."""
    return sorted(set(re.findall(r"`([\w/.-]+\.py)`", text)))


def _exists(path: str) -> bool:
    """A path as the README writes it: from the root, from ``src/graspopt``, or a tail of a repository path."""
    if (ROOT / path).is_file() or (ROOT / "src" / "graspopt" / path).is_file():
        return True
    return any(p.as_posix().endswith("/" + path) for d in ("src", "tests", "studies") for p in (ROOT / d).rglob("*.py"))


def test_readme_names_only_python_files_that_exist() -> None:
    """The README named six files of the flat layout for a round after issue 9 moved them."""
    files = _named_python_files((ROOT / "README.md").read_text())
    assert len(files) >= 20
    assert [f for f in files if not _exists(f)] == []


def test_the_readme_check_fails_on_a_moved_file() -> None:
    named = _named_python_files("see `positioning.py` and `tests/test_cones.py`")
    assert named == ["positioning.py", "tests/test_cones.py"]
    assert not _exists("positioning.py") and not _exists("tests/test_cones.py")
    assert _exists("solvers/closed_form.py") and _exists("tests/contact/test_cones.py")
