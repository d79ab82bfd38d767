"""Import MuJoCo, or say how to install it (the optional extra ``sim``)."""

from __future__ import annotations

from types import ModuleType

from ..errors import MissingDependency

__all__ = ["require_mujoco"]


def require_mujoco() -> ModuleType:
    """The ``mujoco`` module.

    Raises:
        MissingDependency: MuJoCo is not installed (``pip install 'graspopt[sim]'``).
    """
    try:
        import mujoco
    except ImportError as exc:
        raise MissingDependency("mujoco", "sim", "graspopt.sim") from exc
    return mujoco
