"""The package's public surface: no export hides a submodule, every name in __all__ exists."""

from __future__ import annotations

import importlib
import pkgutil
import types

import graspopt


def test_no_export_shadows_a_submodule() -> None:
    # `import graspopt.X as m` reads the attribute graspopt.X: a function exported under a
    # module's name would be returned instead of the module.
    for info in pkgutil.iter_modules(graspopt.__path__):
        module = importlib.import_module(f"graspopt.{info.name}")
        assert isinstance(getattr(graspopt, info.name, module), types.ModuleType), info.name


def test_every_export_exists() -> None:
    missing = [name for name in graspopt.__all__ if not hasattr(graspopt, name)]
    assert missing == []
