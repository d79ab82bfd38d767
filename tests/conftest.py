"""Fixtures shared by several test files; a file's own fixture of the same name overrides these."""

from __future__ import annotations

import pytest

from graspopt.model.hand import Hand, load_hand
from graspopt.model.objects import Cube, Sphere
from graspopt.planning.start import initial_grasp


@pytest.fixture(scope="module")
def hand() -> Hand:
    """The prototype hand."""
    return load_hand("prototype")


@pytest.fixture(scope="module")
def proto() -> Hand:
    """The prototype hand (the name test_hand.py and test_nlp.py use)."""
    return load_hand("prototype")


@pytest.fixture(scope="module")
def allegro() -> Hand:
    """The Allegro right hand of example-robot-data."""
    return load_hand("allegro-right")


@pytest.fixture(scope="module")
def starts(hand):
    """The paper's start on the prototype for the 70 mm sphere and the 70 mm cube."""
    return {"sphere": initial_grasp(hand, Sphere(diameter=0.070)), "cube": initial_grasp(hand, Cube(size=0.070))}
