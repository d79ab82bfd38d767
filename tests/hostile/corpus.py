"""The hostile corpus's shared parts: the objects it attacks and the documented outcome check.

Imported as ``from corpus import ...`` by the ``test_hostile_*.py`` files (pytest's prepend
import mode puts this folder on ``sys.path``). Each case asserts one documented outcome:

- a refusal: the named graspopt error class, and a message that names the argument;
- an answer: checked against an independent path (libm's sin/cos, forward kinematics).

A raw crash (an exception that is no :class:`graspopt.GraspoptError`) fails the case, and so
does a silent answer where a refusal is documented; :func:`within` turns a hang into a failure.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from functools import cache

import pytest

import graspopt as go


@cache
def proto() -> go.Hand:
    """The prototype hand (one per test process)."""
    return go.load_hand("prototype")


@cache
def start() -> go.Grasp:
    """The paper's start on the prototype (70 mm sphere)."""
    return go.initial_grasp(proto(), go.Sphere(diameter=0.070))


def refused(call: Callable[[], object], error: type[BaseException], *names: str) -> str:
    """Run ``call``; it must raise ``error`` (a GraspoptError) whose message names every ``names``.

    Returns the message. Any other exception propagates: pytest shows it as the raw crash it is.
    """
    assert issubclass(error, go.GraspoptError)
    with pytest.raises(error) as info:
        call()
    message = str(info.value)
    for name in names:
        assert name in message, f"the message does not name {name!r}: {message}"
    assert "\n" not in message, f"not one line: {message!r}"
    return message


def within(seconds: float, call: Callable[[], object]) -> object:
    """``call()``'s result, or a failure if it takes longer than ``seconds`` (a hang)."""
    box: dict[str, object] = {}

    def run() -> None:
        try:
            box["value"] = call()
        except BaseException as exc:  # noqa: BLE001 - re-raised in the test's thread
            box["error"] = exc

    worker = threading.Thread(target=run, daemon=True)
    worker.start()
    worker.join(seconds)
    if worker.is_alive():
        pytest.fail(f"hang: no answer within {seconds} s")
    if "error" in box:
        raise box["error"]  # type: ignore[misc]
    return box.get("value")
