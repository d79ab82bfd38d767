"""Redundancy resolution as a CasADi NLP (see :mod:`graspopt.nlp.program`)."""

from .program import (
    CONTINUATION_STEPS,
    DEFAULT_TOLERANCE,
    QP_SOLVERS,
    RESTART_FOLD,
    RESTART_MOVE,
    ROBUST_QPSOL,
    SOLVERS,
    ConeLine,
    ConstraintValue,
    FingerProblem,
    StepProblem,
    StepResult,
)

__all__ = [
    "DEFAULT_TOLERANCE",
    "QP_SOLVERS",
    "CONTINUATION_STEPS",
    "RESTART_FOLD",
    "RESTART_MOVE",
    "ROBUST_QPSOL",
    "SOLVERS",
    "ConeLine",
    "ConstraintValue",
    "FingerProblem",
    "StepProblem",
    "StepResult",
]
