"""The package as it was at a git revision, importable beside the current one: old against new in one run.

``load("origin/main")`` extracts that revision's ``src/graspopt`` (``git archive``) into a
temporary folder and imports it as the package ``graspopt_old`` (its imports are relative, so
all of it resolves inside the old copy). A benchmark then times the old and the new code
interleaved in one process, on the same load: the ratio holds on a shared machine.
"""

from __future__ import annotations

import importlib.util
import io
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parents[1]
NAME = "graspopt_old"


def load(rev: str) -> ModuleType:
    """The package ``graspopt`` at git revision ``rev`` of this repository, as ``graspopt_old``."""
    if NAME in sys.modules:
        return sys.modules[NAME]
    blob = subprocess.run(
        ["git", "-C", str(ROOT), "archive", rev, "src/graspopt"], check=True, capture_output=True
    ).stdout
    where = Path(tempfile.mkdtemp(prefix="graspopt-old-"))
    with tarfile.open(fileobj=io.BytesIO(blob)) as tar:
        tar.extractall(where, filter="data")
    init = where / "src" / "graspopt" / "__init__.py"
    spec = importlib.util.spec_from_file_location(NAME, init, submodule_search_locations=[str(init.parent)])
    module = importlib.util.module_from_spec(spec)
    sys.modules[NAME] = module
    spec.loader.exec_module(module)
    return module


def submodule(rev: str, name: str) -> ModuleType:
    """``graspopt.<name>`` at ``rev`` (e.g. ``"planning.planner"``)."""
    load(rev)
    return importlib.import_module(f"{NAME}.{name}")
