"""The package's public surface: no export hides a submodule, every name in __all__ exists."""

from __future__ import annotations

import importlib
import pkgutil
import types

import graspopt


def test_no_export_shadows_a_submodule() -> None:
    # `import graspopt.X as m` reads the attribute graspopt.X: a function exported under a
    # module's name would be returned instead of the module.
    # Every package is walked: graspopt itself and each stage's subpackage.
    for info in pkgutil.walk_packages(graspopt.__path__, "graspopt."):
        if info.name.startswith("graspopt.sim.") and info.name != "graspopt.sim.contact":
            continue  # needs the optional MuJoCo
        module = importlib.import_module(info.name)
        parent_name, _, leaf = info.name.rpartition(".")
        parent = importlib.import_module(parent_name)
        assert isinstance(getattr(parent, leaf, module), types.ModuleType), info.name


def test_every_export_exists() -> None:
    missing = [name for name in graspopt.__all__ if not hasattr(graspopt, name)]
    assert missing == []
