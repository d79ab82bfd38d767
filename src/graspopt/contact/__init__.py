"""Stage 2, the soft contact: fingertip materials, clearance boxes and grasp equilibrium.

Takes a hand configuration (from :mod:`graspopt.model`) and a fingertip material (Young's
modulus [Pa], Poisson's ratio, friction coefficient) and gives the paper's soft-contact model
(sec. II): the clearance radius r [m] (:mod:`~graspopt.contact.materials`), each fingertip's
contact frame and affine-arithmetic clearance box (:mod:`~graspopt.contact.frames`,
:mod:`~graspopt.contact.affine`, :mod:`~graspopt.contact.fingertips`), and whether some line
between the boxes lies in both friction cones, with its margin [rad]
(:mod:`~graspopt.contact.cones`, :mod:`~graspopt.contact.equilibrium`).
"""
