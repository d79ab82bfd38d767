"""Stage 5, the interface: the command line, JSON reports and plots.

Takes what :mod:`graspopt.planning` gives and shows it to a person: the ``graspopt`` command
(:mod:`~graspopt.interface.cli`; millimetres and degrees at its edge, checked in the units typed
by :mod:`~graspopt.interface.options` and converted by :mod:`graspopt.units`; output paths,
figure files and the versions stamped on JSON in :mod:`~graspopt.interface.outputs`), JSON in
SI units (:mod:`~graspopt.interface.report`), matplotlib figures drawn on the caller's axes
(:mod:`~graspopt.interface.plots`) and terminal progress bars (:mod:`~graspopt.interface.progress`).
"""
