"""Stage 4, planning: what a user plans with.

Takes a hand, a grasped object, a fingertip material and a small displacement of the object
(translation [m], rotation vector [rad]) and gives the start grasp
(:mod:`~graspopt.planning.start`), a step-by-step plan of joint angles [rad] that keeps the
initial grasp equilibrium (:mod:`~graspopt.planning.planner`), the θ1 domains [rad] by the
paper's formula and by continuation (:mod:`~graspopt.planning.domain`,
:mod:`~graspopt.planning.continuation`), the friction calibration against measured domains
(:mod:`~graspopt.planning.calibration`) and the paper's four tasks
(:mod:`~graspopt.planning.tasks`).
"""
