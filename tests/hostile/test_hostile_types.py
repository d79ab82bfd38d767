"""Wrong types at every public entry point: each is an InvalidInput naming the argument.

The corpus is every (entry point, argument) pair below crossed with the wrong values of the
argument's kind; ``SEED`` also draws random junk (strings, byte strings, nested lists) per
kind, so the corpus is the same on every run. Nothing may crash raw (AttributeError,
TypeError, numpy's "could not convert string to float") or be accepted silently.
"""

from __future__ import annotations

import math
import random
from dataclasses import replace

import numpy as np
import pytest
from corpus import proto, refused, start

import graspopt as go
from graspopt.errors import FrameNotFound, InvalidInput
from graspopt.solvers.nlp import FingerProblem, StepProblem

SEED = 14


def _junk(rng: random.Random) -> list[object]:
    """Random junk of no graspopt type: a word, bytes, a dict, a set, a complex, an object."""
    word = "".join(rng.choice("abcxyz_<>/") for _ in range(rng.randint(1, 12)))
    return [word, word.encode(), {word: rng.random()}, {rng.randint(0, 9)}, complex(rng.random(), 1.0), object()]


_rng = random.Random(SEED)
_JUNK = _junk(_rng)

#: Wrong values per argument kind (every one documented to be refused with InvalidInput).
BAD = {
    "hand": [None, "prototype", 3, 0.5, ["A", "B"], np.zeros(8), *_JUNK],
    "grasp": [None, "grasp", 3, (0.0, 0.0, 0.0), {"q": 0}, *_JUNK[2:]],
    "finger": [None, 3, 1.5, ["A"], ("A", "B"), np.array("A"), {"A"}, b"A"],
    "vector": ["abc", "0 0 0", None, b"xyz", {"x": 1}, ["a", "b", "c"], [1.0, "b", 2.0], object()],
    "q": ["abc", None, b"q", {"q": 1}, ["A"] * 8, [[1, 2], [3]], object()],
    "scalar": ["1.5", None, b"1", [0.1], (0.1, 0.2), {"x": 1}, True, complex(1, 1), math.nan, math.inf],
    "names": [3, 1.5, "AB", b"AB", np.array(["A", "B"])],
    "object": ["sphere", 0.07, None, (0.0, 0.0, 0.0), go.Displacement()],
}


def _entries() -> dict[str, tuple[str, str, object]]:
    """Entry point -> (argument kind, argument name, a function of the bad value)."""
    mat = "ecoflex-00-30"
    d = go.Displacement(translation=(0.0, 0.0, 0.002))

    def g():  # noqa: ANN202
        return start()

    def c() -> np.ndarray:
        return start().contacts["A"]

    def w() -> float:
        return proto().distal_angle("A", start().q)

    contact = go.resolve_contact(mat)
    return {
        "plan.hand": ("hand", "hand", lambda v: go.plan(v, g(), d, mat)),
        "plan.grasp": ("grasp", "grasp", lambda v: go.plan(proto(), v, d, mat)),
        "plan.displacement": ("object", "displacement", lambda v: go.plan(proto(), g(), v, mat)),
        "equilibrium.hand": ("hand", "hand", lambda v: go.equilibrium(v, g().q, mat)),
        "equilibrium.q": ("q", "q", lambda v: go.equilibrium(proto(), v, mat)),
        "equilibrium.fingers": ("names", "fingers", lambda v: go.equilibrium(proto(), g().q, mat, fingers=v)),
        "initial_grasp.hand": ("hand", "hand", lambda v: go.initial_grasp(v, go.Sphere())),
        "initial_grasp.obj": ("object", "obj", lambda v: go.initial_grasp(proto(), v)),
        "initial_grasp.fingers": ("names", "fingers", lambda v: go.initial_grasp(proto(), fingers=v)),
        "initial_grasp.q": ("q", "q", lambda v: go.initial_grasp(proto(), go.Sphere(), q=v)),
        "initial_grasp.height": ("scalar", "height", lambda v: go.initial_grasp(proto(), height=v)),
        "closed_form.hand": ("hand", "hand", lambda v: go.closed_form(v, "A", c(), w())),
        "closed_form.finger": ("finger", "finger", lambda v: go.closed_form(proto(), v, c(), w())),
        "closed_form.point": ("vector", "point", lambda v: go.closed_form(proto(), "A", v, w())),
        "closed_form.omega": ("scalar", "omega", lambda v: go.closed_form(proto(), "A", c(), v)),
        "closed_form.q_near": ("q", "q_near", lambda v: go.closed_form(proto(), "A", c(), w(), q_near=v)),
        "closed_form_batch.hand": ("hand", "hand", lambda v: go.closed_form_batch(v, "A", [c()], [w()])),
        "closed_form_batch.finger": ("finger", "finger", lambda v: go.closed_form_batch(proto(), v, [c()], [w()])),
        "closed_form_batch.point": ("vector", "point", lambda v: go.closed_form_batch(proto(), "A", v, [w()])),
        "analytic_domain.hand": ("hand", "hand", lambda v: go.analytic_domain(v, g(), mat, "A")),
        "analytic_domain.grasp": ("grasp", "grasp", lambda v: go.analytic_domain(proto(), v, mat, "A")),
        "analytic_domain.finger": ("finger", "finger", lambda v: go.analytic_domain(proto(), g(), mat, v)),
        "continuation_domain.hand": ("hand", "hand", lambda v: go.continuation_domain(v, g(), mat, "A")),
        "continuation_domain.grasp": ("grasp", "grasp", lambda v: go.continuation_domain(proto(), v, mat, "A")),
        "continuation_domain.finger": ("finger", "finger", lambda v: go.continuation_domain(proto(), g(), mat, v)),
        "continuation_domain.tolerance": (
            "scalar",
            "tolerance",
            lambda v: go.continuation_domain(proto(), g(), mat, "A", tolerance=v),
        ),
        "continuation_domain.max_angle": (
            "scalar",
            "max_angle",
            lambda v: go.continuation_domain(proto(), g(), mat, "A", max_angle=v),
        ),
        "calibrate_friction.hand": ("hand", "hand", lambda v: go.calibrate_friction(v, g(), mat, (-0.5, 0.5))),
        "calibrate_friction.grasp": ("grasp", "grasp", lambda v: go.calibrate_friction(proto(), v, mat, (-0.5, 0.5))),
        "calibrate_friction.measured": ("scalar", "measured", lambda v: go.calibrate_friction(proto(), g(), mat, v)),
        "beta.hand": ("hand", "hand", lambda v: go.beta(v, "A", g().q, g().com)),
        "beta.finger": ("finger", "finger", lambda v: go.beta(proto(), v, g().q, g().com)),
        "beta.q": ("q", "q", lambda v: go.beta(proto(), "A", v, g().com)),
        "beta.com": ("vector", "com", lambda v: go.beta(proto(), "A", g().q, v)),
        "Hand.finger": ("finger", "finger", lambda v: proto().finger(v)),
        "Hand.contact_points": ("q", "q", lambda v: proto().contact_points(v)),
        "Hand.frame_placement": ("finger", "frame", lambda v: proto().frame_placement(v, g().q)),
        "Hand.contact_jacobian": ("finger", "finger", lambda v: proto().contact_jacobian(v, g().q)),
        "Hand.distal_angle": ("finger", "finger", lambda v: proto().distal_angle(v, g().q)),
        "Sphere.diameter": ("scalar", "diameter", lambda v: go.Sphere(diameter=v)),
        "Sphere.com": ("vector", "com", lambda v: go.Sphere(com=v)),
        "Cube.size": ("scalar", "size", lambda v: go.Cube(size=v)),
        "Displacement.translation": ("vector", "translation", lambda v: go.Displacement(translation=v)),
        "Displacement.rotation_vector": ("vector", "rotation_vector", lambda v: go.Displacement(rotation_vector=v)),
        "Displacement.from_axis_angle.axis": ("vector", "axis", lambda v: go.Displacement.from_axis_angle(v, 0.1)),
        "Displacement.from_axis_angle.angle": (
            "scalar",
            "angle",
            lambda v: go.Displacement.from_axis_angle((0, 1, 0), v),
        ),
        "hand_urdf.params": ("object", "params", lambda v: go.hand_urdf(v)),
        "HandParameters.l2": ("scalar", "l2", lambda v: go.HandParameters(l2=v)),
        "StepProblem.hand": ("hand", "hand", lambda v: StepProblem(v, g(), contact)),
        "StepProblem.grasp": ("grasp", "grasp", lambda v: StepProblem(proto(), v, contact)),
        "FingerProblem.hand": ("hand", "hand", lambda v: FingerProblem(v, g(), "A")),
        "FingerProblem.finger": ("finger", "finger", lambda v: FingerProblem(proto(), g(), v)),
        "cross_validate.hand": ("hand", "hand", lambda v: go.cross_validate(v, n=1)),
        "cross_validate.fingers": ("names", "fingers", lambda v: go.cross_validate(proto(), v, n=1)),
        "cross_validate.limit_margin": (
            "scalar",
            "limit_margin",
            lambda v: go.cross_validate(proto(), n=1, limit_margin=v),
        ),
    }


ENTRIES = _entries()
# Values that are valid for that argument (its default, or a pair where a pair is expected).
_SKIP = {
    ("calibrate_friction.measured", 4),  # (0.1, 0.2) is a pair
    ("plan.displacement", 4),  # Displacement() is a displacement
    ("initial_grasp.obj", 2),  # None is the default sphere
    ("initial_grasp.q", 1),  # None asks for the paper's start
    ("closed_form.q_near", 1),  # None is the default
    ("initial_grasp.height", 1),  # None is the default
}
CASES = [
    pytest.param(name, i, id=f"{name}-{i}")
    for name, (kind, _, _) in ENTRIES.items()
    for i in range(len(BAD[kind]))
    if (name, i) not in _SKIP
]


@pytest.mark.parametrize(("entry", "index"), CASES)
def test_wrong_type_is_invalid_input_naming_the_argument(entry: str, index: int) -> None:
    kind, argument, call = ENTRIES[entry]
    value = BAD[kind][index]
    refused(lambda: call(value), InvalidInput, argument)


@pytest.mark.parametrize("name", ["Z", "a", "", "A "])
def test_an_unknown_finger_name_is_frame_not_found_listing_the_fingers(name: str) -> None:
    message = refused(lambda: proto().finger(name), FrameNotFound, "finger", "available: A, B")
    assert repr(name) in message


def test_a_finger_of_another_hand_is_refused() -> None:
    """A Finger of another hand is never used silently with this hand's frames."""
    allegro = go.load_hand("allegro-right")
    for foreign in (allegro.finger("index"), replace(proto().finger("A"), contact_frame_id=3)):
        refused(lambda: proto().finger(foreign), InvalidInput, "finger", "another hand")  # noqa: B023
        refused(lambda: go.closed_form(proto(), foreign, start().contacts["A"], 0.3), InvalidInput, "finger")  # noqa: B023
        refused(lambda: proto().distal_angle(foreign, start().q), InvalidInput, "finger")  # noqa: B023
    # The same URDF loaded twice gives equal fingers: accepted.
    assert proto().finger(go.load_hand("prototype").finger("A")) is proto().finger("A")


@pytest.mark.parametrize("fingers", [3, "A", b"A", None.__class__, np.array(["A"])])
def test_contact_frames_refuses_fingers_that_are_not_a_list_of_names(fingers: object) -> None:
    from graspopt.contact.fingertips import contact_frames

    hand = proto()
    refused(lambda: contact_frames(hand, hand.neutral(), fingers=fingers), InvalidInput, "fingers", "finger names")
    assert set(contact_frames(hand, hand.neutral(), fingers=["A"])) == {"A"}
