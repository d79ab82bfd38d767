"""The ring start of generated n-finger hands (graspopt.planning.ring)."""

from __future__ import annotations

import numpy as np
import pytest

from graspopt import Cube, HandParameters, Sphere, load_hand
from graspopt.errors import UnsupportedFingerStructure
from graspopt.planning.ring import ring_grasp


@pytest.mark.parametrize("n", [2, 3, 4])
def test_every_fingertip_touches_the_object_with_its_distal_link_along_the_axis(n: int) -> None:
    hand = load_hand(HandParameters(name=f"ring{n}", n_fingers=n))
    for obj in (Sphere(), Cube(size=0.05)):
        grasp = ring_grasp(hand, obj, height=0.09)
        contacts = np.stack([grasp.contacts[f] for f in grasp.fingers])
        np.testing.assert_allclose(grasp.obj.surface_distance(contacts), 0.0, atol=1e-9)
        for f in grasp.fingers:
            # the pad normal is horizontal (distal link parallel to the palm axis z), towards the COM
            normal = hand.pad_normal(f, grasp.q)
            assert abs(normal[2]) < 1e-9
            to = grasp.obj.com - grasp.contacts[f]
            assert normal @ to / np.linalg.norm(to) > 1 - 1e-9
        assert grasp.obj.com[2] > 0.0


def test_fingers_that_do_not_share_a_yaw_axis_are_refused() -> None:
    hand = load_hand("allegro-right")
    with pytest.raises(UnsupportedFingerStructure):
        ring_grasp(hand, fingers=("index", "thumb"))
