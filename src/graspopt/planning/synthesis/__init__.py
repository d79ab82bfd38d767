"""Grasp synthesis: a start for any hand, found by optimisation (issue 10 §2).

``synthesize_grasp(hand, obj, material)`` returns a two-finger :class:`~graspopt.Grasp` of a
sphere or a cube (placed and turned) for hands that have no paper's start. It solves one CasADi NLP
(:mod:`~graspopt.planning.synthesis.problem`: the grasping fingers' joints and the object's
position) from seeded starts (:mod:`~graspopt.planning.synthesis.starts`: sampled poses that
nearly pinch the object) and keeps the grasp with the largest measure
(:class:`SynthesisWeights`): equilibrium margin, distance to the joint limits, contact-Jacobian
conditioning — and, by default, 5 mm of motion room: every contact must also be reachable at
c ± :data:`~graspopt.planning.synthesis.synthesize.ROOM` along each world axis, with
:data:`~graspopt.planning.synthesis.synthesize.MOTION_MARGIN` (5°) of equilibrium margin (falling
back, said in ``why``, to the grasp without room where none keeps both). Each start is solved
without room first and the room NLP from that grasp, in one pass. Every accepted grasp is
checked by independent paths: Pinocchio FK puts each
contact on the surface to :data:`~graspopt.planning.synthesis.synthesize.ACCEPT_TOLERANCE`,
and :func:`graspopt.equilibrium` (the 16-line test) holds with the asked margin.

Deterministic: the starts come from ``numpy.random.default_rng([seed, pair index])`` and
IPOPT is deterministic, so the same arguments give the same grasp. ``fingers=None`` tries
every pair (the ``max_pairs`` best sampled pinches are solved) and ``grasp.synthesis.why``
says why the chosen one won. A grasp that cannot exist raises
:class:`~graspopt.errors.GraspNotFound` with the best residual and what to change.

Three and four fingers (:mod:`~graspopt.planning.synthesis.sets`, a sphere; and any finger set
against the object's weight, ``wrench="gravity"``): the same NLP with the n-finger equilibrium
of :mod:`graspopt.contact.wrench` written as force rows (:mod:`~graspopt.solvers.nlp.forces`:
per fingertip a force at a corner of its clearance box inside the model's pyramid shrunk by the
margin, force and torque balance); every grasp is confirmed by :func:`graspopt.equilibrium` with
those fingers. ``fingers=None`` on a hand of three fingers or more also solves the best-started
set, which replaces the best pair only when its measure beats the pair's by
:data:`~graspopt.planning.synthesis.sets.SET_ADVANTAGE`.
"""

from .synthesize import (
    CLEARANCE,
    FACING_TOLERANCE,
    LIMIT_MARGIN,
    MOTION_MARGIN,
    ROOM,
    PairOutcome,
    SynthesisReport,
    SynthesisWeights,
    synthesize_grasp,
)

__all__ = [
    "CLEARANCE",
    "FACING_TOLERANCE",
    "LIMIT_MARGIN",
    "MOTION_MARGIN",
    "ROOM",
    "PairOutcome",
    "SynthesisReport",
    "SynthesisWeights",
    "synthesize_grasp",
]
