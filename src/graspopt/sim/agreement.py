"""Does the 16-line test predict what MuJoCo's pads do? Seeded random tangent grasps, both ways.

A random grasp of the prototype (its own seed, no study uses these): the 70 mm sphere's centre
moved from the paper's start by U(±30 mm) per axis, each finger's plane turned about its yaw
axis (θ1) to contain the centre, each pad tilted in it by ψ ~ U(−60°, 60°) (positive: the
pad's top towards the other finger, as in Fig. 7) and put *tangent* to the sphere — its
contact point at ``centre − R n`` — by the closed form. A draw whose pads cannot be placed
or squeezed (a joint limit, out of reach) is drawn again from the same generator, and counted.
For tangent contacts the line between them makes the same angle with both normals, so the
test turns on how far the two normals are from antipodal, against 2λ and the clearance.

- **Model**: the 16-line test (:func:`graspopt.contact.cones.pair_equilibrium`) on those two
  contact frames, with the material's μ and clearance radius r. It ignores gravity (two
  forces along one line), so the physics runs without gravity too.
- **Physics**: MuJoCo's model of the hand (:func:`graspopt.sim.model.build_model`, with
  the pad variant ``pad``: :data:`graspopt.sim.clearance_pad.PAD_VARIANTS`), the servos
  ramped to the squeezed grasp and held (1 s) with gravity off;
  the object **escaped** when its centre left its place by 1 mm (nothing else moves it) plus,
  for a clearance pad (``"slide"``, ``"ball"``), the clearance r: such a pad yields with the
  object by up to r (its joint's travel), which is the model's own allowance, not an escape.

The prediction *holds* agrees with *stayed*, *fails* with *escaped*.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..contact.cones import pair_equilibrium
from ..contact.frames import ContactFrame
from ..contact.materials import resolve_contact
from ..errors import GraspoptError
from ..model.hand import Hand, load_hand
from ..model.objects import Sphere
from ..planning.start import initial_grasp
from ..solvers.closed_form import closed_form
from .model import SimSettings, build_model, hand_parameters
from .run import Simulation, squeeze_depths, squeezed

__all__ = ["AgreementCase", "random_case"]

#: Range of the pad tilt ψ [rad] and of the sphere's offset per axis [m] (our choice: a
#: sideways offset of up to 30 mm turns both finger planes by up to ≈ 25°, so that the
#: normals leave antipodality by more than 2λ in a good share of the draws).
TILT_RANGE = (math.radians(-60.0), math.radians(60.0))
OFFSET_RANGE = 0.030
#: Hold after the grasp settled [s], and the escape that counts [m].
HOLD = 1.0
ESCAPE = 0.001


@dataclass(frozen=True)
class AgreementCase:
    """One random grasp, predicted and simulated.

    Attributes:
        seed: Its seed.
        material: Fingertip material.
        pad: The simulated pad variant (:data:`graspopt.sim.clearance_pad.PAD_VARIANTS`).
        tilts: (ψ_A, ψ_B) [rad].
        offset: Sphere centre from the paper's start (x, y, z) [m].
        predicted_holds: The 16-line test's verdict.
        margin: The best line's margin [rad].
        holds_without_clearance: The test's verdict with r = 0 (the rigid antipodal test).
        escaped: Whether MuJoCo's sphere left its place by 1 mm (+ r for a clearance pad).
        redraws: How many draws of this seed were unreachable before it.
    """

    seed: int
    material: str
    pad: str
    tilts: tuple[float, float]
    offset: tuple[float, float, float]
    predicted_holds: bool
    margin: float
    holds_without_clearance: bool
    escaped: bool
    redraws: int

    @property
    def agrees(self) -> bool:
        """Prediction and physics agree."""
        return self.predicted_holds != self.escaped


def random_case(seed: int, material: str, *, hand: Hand | None = None, pad: str = "capsule") -> AgreementCase:
    """Draw, predict and simulate one random tangent grasp (module docstring) with the pad variant ``pad``.

    The draw depends on the seed alone, so every pad variant sees the same grasps.

    Raises:
        InvalidInput: a hand the simulation cannot build; an unknown pad variant.
        UnknownMaterial: an unknown material.
    """
    settings = SimSettings(pad=pad)
    h = load_hand() if hand is None else hand
    params = hand_parameters(h)
    start = initial_grasp(h, Sphere())
    contact = resolve_contact(material)
    rng = np.random.default_rng(seed)
    radius = start.obj.half_width
    redraws = 0
    data = h.model.createData()
    pin.forwardKinematics(h.model, data, start.q)
    while True:
        tilts = rng.uniform(*TILT_RANGE, 2)
        offset = rng.uniform(-1.0, 1.0, 3) * OFFSET_RANGE
        centre = start.obj.com + offset
        q = start.q.copy()
        frames = []
        try:
            for f, psi in zip(start.fingers, tilts, strict=True):
                # The finger plane turned about the yaw axis (θ1) to contain the centre.
                _, _, e_z = h.finger_axes(f, start.q)
                base = data.oMi[h.finger(f).joint_ids[0]].translation
                e_x = (centre - base) - float((centre - base) @ e_z) * e_z
                e_x /= np.linalg.norm(e_x)
                omega = math.pi / 2 - psi
                n = math.sin(omega) * e_x - math.cos(omega) * e_z
                d = math.cos(omega) * e_x + math.sin(omega) * e_z
                point = centre - radius * n
                q = closed_form(h, f, point, omega, q_near=q).solution.apply(h, q)
                frames.append(ContactFrame(point, n, d))
            sim = build_model(start.obj.moved_to(centre), material, params, settings)
            depths = squeeze_depths(sim, h, q, start.fingers)
            q_squeezed = squeezed(h, q, depths)
        except GraspoptError:
            redraws += 1
            continue
        break
    pair = pair_equilibrium(frames[0], frames[1], contact.friction_coefficient, contact.clearance_radius)
    rigid = pair_equilibrium(frames[0], frames[1], contact.friction_coefficient, 0.0)
    escape = ESCAPE + (0.0 if pad == "capsule" else contact.clearance_radius)
    run = Simulation(sim, q, criterion="escape", drop_distance=escape)
    run.grasp(q_squeezed, gravity=False)
    run.hold(HOLD)
    escaped = run.dropped or float(np.linalg.norm(run.com - centre)) > escape
    return AgreementCase(
        int(seed),
        contact.material.name,
        pad,
        (float(tilts[0]), float(tilts[1])),
        (float(offset[0]), float(offset[1]), float(offset[2])),
        bool(pair.holds),
        float(pair.margin),
        bool(rigid.holds),
        bool(escaped),
        redraws,
    )
