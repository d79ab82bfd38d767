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


def _modules_after(code: str) -> set[str]:
    """Top-level modules loaded by a fresh interpreter that runs ``code``."""
    import subprocess
    import sys

    probe = code + "\nimport sys; print(' '.join(sorted({m.split('.')[0] for m in sys.modules})))"
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True).stdout
    return set(out.strip().splitlines()[-1].split())


HEAVY = {"pinocchio", "casadi", "yourdfpy", "trimesh", "scipy", "matplotlib", "mujoco", "numba", "llvmlite"}


def test_import_and_help_load_no_heavy_dependency() -> None:
    # import graspopt: the exports are lazy (PEP 562 __getattr__)
    assert _modules_after("import graspopt") & (HEAVY | {"numpy"}) == set()
    # graspopt --help builds the parser only: no planner, no Pinocchio
    help_code = "from graspopt.interface.cli import main\ntry:\n    main(['--help'])\nexcept SystemExit:\n    pass"
    assert _modules_after(help_code) & HEAVY == set()


def test_planning_loads_no_urdf_generator_plots_or_casadi() -> None:
    code = (
        "import graspopt as go\nh = go.load_hand('prototype')\ng = go.initial_grasp(h, go.Sphere())\n"
        "go.plan(h, g, go.Displacement(translation=(0, 0, 0.002)), 'ecoflex-00-30')"
    )
    loaded = _modules_after(code)
    assert "pinocchio" in loaded
    # A plan may load numba (the closed form's compiled core, issue 12's numba policy): that the
    # compiled and the interpreted core agree is tests/solvers/test_closed_form_core.py. numba's
    # import loads scipy when it is installed (numba/__init__.py checks its version), so scipy
    # comes with numba; the URDF generator's yourdfpy and trimesh still stay out.
    assert loaded & {"yourdfpy", "trimesh", "matplotlib", "casadi"} == set()


def test_lazy_exports_are_the_defining_modules_objects() -> None:
    from graspopt import closed_form, load_hand
    from graspopt.model.hand import load_hand as defined
    from graspopt.solvers.closed_form import closed_form as cf

    assert load_hand is defined and closed_form is cf
    assert set(graspopt.__all__) <= set(dir(graspopt))
