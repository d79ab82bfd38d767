"""Stage 3, redundancy resolution: the joint angles that put each fingertip on its target.

Takes a hand (:mod:`graspopt.model`), contact targets [m] and the fixed-β rule [rad], and gives
joint angles [rad] two independent ways: the paper's closed form, eqs. 1–10, all branches and
limits (:mod:`~graspopt.solvers.closed_form`), and a CasADi NLP with the fixed-β constraint and
the friction cones of :mod:`graspopt.contact` (:mod:`~graspopt.solvers.nlp`) for fingers the
closed form cannot handle. :mod:`~graspopt.solvers.crossval` checks each against the other.
"""
