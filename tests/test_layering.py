"""The package's layering: every import goes from a stage to itself or to a stage on its left.

    model -> contact -> solvers -> planning -> interface      (sim beside interface)

``errors`` and ``units`` serve every stage and import no other part of graspopt; ``checks`` (the
argument checks) serves every stage too and imports only those two. The CLI
(interface) may drive the simulator; the simulator never imports the interface. The imports are
read with ``ast`` from the source, lazy (function-level) imports included.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import graspopt

PACKAGE = Path(graspopt.__file__).resolve().parent

# stage -> the stages it may import from (itself included)
SHARED = {"errors", "units", "checks"}
ALLOWED = {
    "errors": set(),
    "units": set(),
    "checks": {"errors", "units"},
    "model": {"model"} | SHARED,
    "contact": {"model", "contact"} | SHARED,
    "solvers": {"model", "contact", "solvers"} | SHARED,
    "planning": {"model", "contact", "solvers", "planning"} | SHARED,
    "sim": {"model", "contact", "solvers", "planning", "sim"} | SHARED,
    "interface": {"model", "contact", "solvers", "planning", "sim", "interface"} | SHARED,
}
TOP = {"__init__", "__main__"}  # the package's front door re-exports every stage


def module_name(path: Path, root: Path = PACKAGE) -> list[str]:
    """``graspopt/contact/cones.py`` -> ``["contact", "cones"]`` (``__init__`` kept)."""
    return list(path.relative_to(root).with_suffix("").parts)


def imported_modules(source: str, parts: list[str]) -> list[tuple[int, list[str]]]:
    """(line, target parts below graspopt) of every graspopt import in ``source``."""
    package = parts[:-1]  # the package the module lives in (for __init__ too: its own folder)
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - (node.level - 1)]
                target = base + (node.module.split(".") if node.module else [])
                if not target:  # "from .. import x" up to graspopt: a stage, or a name of the front door
                    for alias in node.names:
                        out.append((node.lineno, [alias.name] if alias.name in set(ALLOWED) | TOP else []))
                    continue
                out.append((node.lineno, target))
            elif node.module and node.module.split(".")[0] == "graspopt":
                out.append((node.lineno, node.module.split(".")[1:]))
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "graspopt":
                    out.append((node.lineno, alias.name.split(".")[1:]))
    return out


def violations(source: str, parts: list[str], where: str) -> list[str]:
    """Every import of ``source`` (module ``parts``) that reaches a stage to its right."""
    stage = parts[0]
    if stage in TOP:
        return []
    bad = []
    for line, target in imported_modules(source, parts):
        if not target:  # the package itself ("from .. import __version__")
            if stage != "interface":
                bad.append(f"{where}:{line}: graspopt (the front door) imported from stage {stage!r}")
            continue
        if target[0] in TOP:
            continue
        if target[0] not in ALLOWED:
            bad.append(f"{where}:{line}: imports graspopt.{'.'.join(target)}, which belongs to no stage")
        elif target[0] not in ALLOWED[stage]:
            bad.append(
                f"{where}:{line}: stage {stage!r} imports graspopt.{'.'.join(target)} "
                f"(stage {target[0]!r} is to its right)"
            )
    return bad


def test_every_module_belongs_to_a_stage() -> None:
    strays = [str(p.relative_to(PACKAGE)) for p in PACKAGE.rglob("*.py") if module_name(p)[0] not in set(ALLOWED) | TOP]
    assert strays == []


def test_no_import_goes_to_a_stage_on_the_right() -> None:
    bad = []
    for path in sorted(PACKAGE.rglob("*.py")):
        bad += violations(path.read_text(encoding="utf-8"), module_name(path), str(path.relative_to(PACKAGE)))
    assert bad == [], "\n".join(bad)


@pytest.mark.parametrize(
    ("parts", "source", "offender"),
    [
        (["model", "hand"], "from ..planning.planner import plan\n", "graspopt.planning.planner"),
        (["contact", "cones"], "def f():\n    from ..solvers.closed_form import closed_form\n", "graspopt.solvers"),
        (["solvers", "nlp", "step"], "from ...interface.report import table\n", "graspopt.interface.report"),
        (["sim", "run"], "from ..interface import report\n", "graspopt.interface"),
        (["model", "objects"], "import graspopt.contact.cones\n", "graspopt.contact.cones"),
        (["errors"], "from .model import hand\n", "graspopt.model"),
        (["checks"], "from .model.hand import Hand\n", "graspopt.model.hand"),
        (["planning", "tasks"], "from .. import __version__\n", "front door"),
    ],
)
def test_the_check_names_the_offending_import(parts: list[str], source: str, offender: str) -> None:
    bad = violations(source, parts, "x.py")
    assert len(bad) == 1 and offender in bad[0], bad


def test_the_check_accepts_imports_to_the_left() -> None:
    src = "from ..model.hand import Hand\nfrom ..errors import InvalidInput\nfrom .cones import pair_equilibrium\n"
    assert violations(src, ["contact", "fingertips"], "x.py") == []
    assert violations("from ..sim import simulate_tasks\n", ["interface", "cli"], "x.py") == []
