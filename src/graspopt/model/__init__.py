"""Stage 1, the model: the hand and what it holds, as Pinocchio and the URDF describe them.

Takes a URDF (a path, its text, a built-in name, or :class:`~graspopt.model.generator.HandParameters`
for a generated hand) and gives a :class:`~graspopt.model.hand.Hand`: its fingers, joint limits
[rad], forward kinematics [m] (compiled in :mod:`~graspopt.model.kinematics`, CasADi in
:mod:`~graspopt.model.symbolic`, both from the one chain of :mod:`~graspopt.model.chain`), the
paper's finger structure (:mod:`~graspopt.model.structure`), the grasped objects
(:mod:`~graspopt.model.objects`, sizes [m]) and the grasp they form
(:mod:`~graspopt.model.grasp`: contacts [m] and β [rad]). Nothing here knows about friction.
"""
