"""Pictures of a simulated state: MuJoCo's offscreen renderer, or a matplotlib drawing.

MuJoCo renders headless through EGL or OSMesa, chosen by the ``MUJOCO_GL`` environment
variable *before* ``mujoco`` is imported (the studies set ``MUJOCO_GL=egl`` unless it is
set). Where no offscreen context can be made, :func:`draw_state` draws the simulated bodies'
poses (read from MuJoCo's ``geom_xpos`` / ``geom_xmat``) projected on the finger plane
(world XZ) with matplotlib.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ._mujoco import require_mujoco
from .model import SimModel

__all__ = ["draw_state", "render_state"]


def _forward(sim: SimModel, state: np.ndarray) -> Any:
    mujoco = require_mujoco()
    data = sim.data()
    data.qpos[:] = state
    mujoco.mj_forward(sim.model, data)
    return data


def render_state(sim: SimModel, state: np.ndarray, width: int = 480, height: int = 360) -> np.ndarray:
    """Render ``qpos`` ``state`` with the model's ``front`` camera (looking along +y).

    Returns:
        An RGB image ``(height, width, 3)`` of uint8.

    Raises:
        Exception: whatever MuJoCo raises when no offscreen GL context can be made (callers
            fall back to :func:`draw_state`).
    """
    mujoco = require_mujoco()
    data = _forward(sim, state)
    renderer = mujoco.Renderer(sim.model, height, width)
    try:
        renderer.update_scene(data, camera="front")
        return renderer.render().copy()
    finally:
        renderer.close()


def draw_state(ax: Any, sim: SimModel, state: np.ndarray) -> None:
    """Draw the simulated bodies of ``state`` on a matplotlib axis, world XZ plane [mm]."""
    from matplotlib.patches import Circle, Polygon

    mujoco = require_mujoco()
    m = sim.model
    data = _forward(sim, state)
    extent = []
    for g in range(m.ngeom):
        kind = int(m.geom_type[g])
        p = data.geom_xpos[g] * 1e3
        R = data.geom_xmat[g].reshape(3, 3)
        size = m.geom_size[g] * 1e3
        rgba = tuple(m.geom_rgba[g])
        extent.append(p[[0, 2]] - np.max(size))
        extent.append(p[[0, 2]] + np.max(size))
        if kind == int(mujoco.mjtGeom.mjGEOM_SPHERE):
            ax.add_patch(Circle((p[0], p[2]), size[0], color=rgba, alpha=0.8))
        elif kind in (int(mujoco.mjtGeom.mjGEOM_CAPSULE), int(mujoco.mjtGeom.mjGEOM_CYLINDER)):
            a, b = p - R[:, 2] * size[1], p + R[:, 2] * size[1]
            r = size[0] * np.array([-(b - a)[2], (b - a)[0]]) / max(np.hypot((b - a)[0], (b - a)[2]), 1e-9)
            quad = [a[[0, 2]] + r, b[[0, 2]] + r, b[[0, 2]] - r, a[[0, 2]] - r]
            ax.add_patch(Polygon(quad, closed=True, color=rgba, alpha=0.9))
            if kind == int(mujoco.mjtGeom.mjGEOM_CAPSULE):
                for end in (a, b):
                    ax.add_patch(Circle((end[0], end[2]), size[0], color=rgba, alpha=0.9))
        elif kind == int(mujoco.mjtGeom.mjGEOM_BOX):
            corners = np.array([[sx, 0, sz] for sx in (-1, 1) for sz in (-1, 1)])[[0, 1, 3, 2]]
            pts = p + (corners * size) @ R.T
            ax.add_patch(Polygon(pts[:, [0, 2]], closed=True, color=rgba, alpha=0.8))
    lo, hi = np.min(extent, axis=0), np.max(extent, axis=0)
    ax.set_xlim(lo[0] - 5, hi[0] + 5)
    ax.set_ylim(lo[1] - 5, hi[1] + 5)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("z [mm]")
