"""Stage 5, the interface: the command line, JSON reports and plots.

Takes what :mod:`graspopt.planning` gives and shows it to a person: the ``graspopt`` command
(:mod:`~graspopt.interface.cli`; millimetres and degrees at its edge, converted by
:mod:`graspopt.units`), JSON in SI units (:mod:`~graspopt.interface.report`), matplotlib figures
(:mod:`~graspopt.interface.plots`) and terminal progress bars (:mod:`~graspopt.interface.progress`).
"""
