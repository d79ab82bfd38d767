"""The paper's four manipulation tasks (Fig. 10, Table III), planned on the prototype.

(a) translate 20 mm along x; (b) translate 15 mm along z; (c) rotate 15° about y;
(d) rotate 15° about y and translate 10 mm along z — each with the 70 mm sphere and the
70 mm cube and each fingertip material (model.md, "Manipulation tasks").

The paper's Fig. 10 caption says "rotated clockwise 15 degrees along y-axis". Seen from −y
(the viewer of Fig. 4's ZX plane, looking along +y), a positive right-handed turn about +y is
clockwise; we take +15° about +y.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType

from ..contact.materials import Material, SoftContact
from ..model.grasp import Grasp
from ..model.hand import Hand
from ..model.objects import Cube, Displacement, GraspedObject, Sphere
from .planner import Plan, plan
from .start import initial_grasp

__all__ = ["PAPER_TABLE_III", "TASKS", "Task", "TaskResult", "run_task", "run_tasks"]


@dataclass(frozen=True)
class Task:
    """One of the paper's tasks.

    Attributes:
        name: ``"a"`` … ``"d"``.
        description: What it does, in the paper's words.
        displacement: The commanded displacement of the object.
    """

    name: str
    description: str
    displacement: Displacement


_DEG = math.pi / 180.0
TASKS: Mapping[str, Task] = MappingProxyType(
    {
        "a": Task("a", "translate 20 mm along x", Displacement(translation=(0.020, 0.0, 0.0))),
        "b": Task("b", "translate 15 mm along z", Displacement(translation=(0.0, 0.0, 0.015))),
        "c": Task("c", "rotate 15 deg about y", Displacement(rotation_vector=(0.0, 15 * _DEG, 0.0))),
        "d": Task(
            "d",
            "rotate 15 deg about y, translate 10 mm along z",
            Displacement(translation=(0.0, 0.0, 0.010), rotation_vector=(0.0, 15 * _DEG, 0.0)),
        ),
    }
)

#: Table III of the paper, the experimental row (mean of 5 trials with the sphere, tracked by
#: an OptiTrack camera): task -> (quantity, commanded, achieved), mm or degrees as printed.
PAPER_TABLE_III: Mapping[str, tuple[tuple[str, float, float], ...]] = MappingProxyType(
    {
        "a": (("T~x [mm]", 20.0, 16.32),),
        "b": (("T~z [mm]", 15.0, 12.01),),
        "c": (("R~y [deg]", 15.0, 15.6),),
        "d": (("T~z [mm]", 10.0, 8.86), ("R~y [deg]", 15.0, 15.8)),
    }
)

#: The paper's objects: a 70 mm sphere and a 70 mm cube (sec. IV-B).
PAPER_OBJECTS: Mapping[str, GraspedObject] = MappingProxyType(
    {"sphere": Sphere(diameter=0.070), "cube": Cube(size=0.070)}
)


@dataclass(frozen=True, eq=False)
class TaskResult:
    """A planned task.

    Attributes:
        task: The task.
        object_name: ``"sphere"`` or ``"cube"``.
        material: The material's name.
        plan: The plan.
    """

    task: Task
    object_name: str
    material: str
    plan: Plan


def run_task(
    hand: Hand,
    task: str | Task,
    obj: str | GraspedObject,
    material: str | Material | SoftContact,
    *,
    solver: str = "auto",
    steps: int | None = None,
    grasp: Grasp | None = None,
) -> TaskResult:
    """Plan one task from the paper's start (:func:`graspopt.planning.start.initial_grasp`).

    ``grasp`` reuses an initial grasp already computed for this hand and object.
    """
    t = TASKS[task] if isinstance(task, str) else task
    o = PAPER_OBJECTS[obj] if isinstance(obj, str) else obj
    grasp = initial_grasp(hand, o) if grasp is None else grasp
    p = plan(hand, grasp, t.displacement, material, solver=solver, steps=steps)
    name = obj if isinstance(obj, str) else o.label
    mat = (
        material
        if isinstance(material, str)
        else getattr(material, "name", getattr(getattr(material, "material", None), "name", "?"))
    )
    return TaskResult(t, name, mat, p)


def run_tasks(
    hand: Hand,
    tasks: Sequence[str],
    objects: Sequence[str],
    materials: Sequence[str],
    *,
    solver: str = "auto",
    steps: int | None = None,
) -> list[TaskResult]:
    """Plan every combination of tasks × objects × materials, in that nesting order.

    The initial grasp is computed once per object and shared.
    """
    grasps = {o: initial_grasp(hand, PAPER_OBJECTS[o]) for o in objects}
    return [
        run_task(hand, t, o, m, solver=solver, steps=steps, grasp=grasps[o])
        for t in tasks
        for o in objects
        for m in materials
    ]
