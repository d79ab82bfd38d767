"""The package as it was at a git revision, importable beside the current one: old against new in one run.

``load("origin/main")`` extracts that revision's ``src/graspopt`` (``git archive``) into a
temporary folder and imports it as the package ``graspopt_old`` (its imports are relative, so
all of it resolves inside the old copy). A benchmark then times the old and the new code
interleaved in one process, on the same load (:func:`interleaved`, CPU time of the thread:
:func:`thread_us`): the ratio holds on a shared machine.

The figures of issue 12 were measured against ``908fb23`` (main before its single-configuration
and batch-equilibrium work): ``python studies/bench_plan.py --old 908fb23``.
"""

from __future__ import annotations

import importlib.util
import io
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from collections.abc import Callable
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


def thread_us(fn: Callable[[], object], n: int) -> float:
    """CPU time of this thread per call of ``fn`` [µs], over ``n`` calls (load on other cores does not count)."""
    t0 = time.thread_time()
    for _ in range(n):
        fn()
    return (time.thread_time() - t0) / n * 1e6


def interleaved(figures: dict[str, Callable[[], float]], repeat: int) -> dict[str, float]:
    """The median of ``repeat`` rounds of each figure, the figures measured in turn within each round."""
    for fn in figures.values():
        fn()  # warm: imports, caches, compilation
    rounds: dict[str, list[float]] = {k: [] for k in figures}
    for _ in range(repeat):
        for k, fn in figures.items():
            rounds[k].append(fn())
    return {k: statistics.median(v) for k, v in rounds.items()}
