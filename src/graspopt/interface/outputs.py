"""Where the command line writes: output paths checked before any work, figures and JSON.

:func:`output_file` and :func:`output_dir` check a path the user gave (``--plot``,
``--plot-dir``, ``hand --generate``) *before* planning, so that a typo costs nothing and is
reported in one line: a directory where a file is expected, a file on the way to a directory,
a place the process may not write (``/proc``, a read-only directory). A missing directory is
created, as ``mkdir -p`` would.

:func:`save_figure` writes a :class:`matplotlib.figure.Figure` through the Agg canvas, to
exactly the path given: it never touches pyplot's global backend, so a Jupyter session that
imports graspopt keeps its own.

:func:`print_json` prints the one JSON object of ``--json``, stamped with the versions of
graspopt, Pinocchio and CasADi that produced it.
"""

from __future__ import annotations

import json
import os
import sys
import tempfile
from importlib import metadata
from pathlib import Path

from ..errors import InvalidInput

__all__ = ["FIGURE_FORMATS", "output_dir", "output_file", "print_json", "save_figure", "versions"]

#: The figure formats ``--plot`` writes, by file suffix (matplotlib's Agg and vector backends).
FIGURE_FORMATS = ("png", "pdf", "svg")

# Pseudo file systems of the kernel: a figure written there is lost or, as root, corrupts state.
_SYSTEM = (Path("/proc"), Path("/sys"), Path("/dev"))


def _refuse_system(flag: str, path: Path) -> None:
    for shown in (path, path.resolve()):  # a symbolic link into /proc is still /proc
        for root in _SYSTEM:
            if shown == root or root in shown.parents:
                raise InvalidInput(
                    f"{flag}: {shown} is inside {root}, a kernel file system; give a path in a normal directory"
                )


def _writable_dir(flag: str, folder: Path, shown: Path) -> None:
    """Create ``folder`` (and parents) and make sure a file can be written in it."""
    for up in (folder, *folder.parents):
        if up.exists():
            if not up.is_dir():
                raise InvalidInput(f"{flag}: cannot write {shown}: {up} is a file, not a directory")
            break
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        raise InvalidInput(f"{flag}: cannot write in {folder}: {exc.strerror or exc}") from None


def output_file(flag: str, text: str, *, suffixes: tuple[str, ...]) -> Path:
    """Check a file the command will write, before any work; return it as an absolute path.

    Args:
        flag: The option, for the message (``"--plot"``).
        text: The path as typed.
        suffixes: The allowed suffixes without the dot; the path must end with one of them
            (``plan.png``), so that what is written is exactly what is reported.

    Raises:
        InvalidInput: no allowed suffix; an existing directory; a file on the way; a kernel
            file system; or a directory the process cannot write in.
    """
    path = Path(text).expanduser().absolute()
    if path.is_dir():
        raise InvalidInput(f"{flag}: {path} is a directory; give a file in it, e.g. {path / ('plan.' + suffixes[0])}")
    suffix = path.suffix.lower().lstrip(".")
    if suffix not in suffixes:
        hint = path.with_name(path.name + "." + suffixes[0]) if not suffix else path.with_suffix("." + suffixes[0])
        raise InvalidInput(
            f"{flag}: expected a file name ending in {' or '.join('.' + s for s in suffixes)}, got {text!r}; "
            f"e.g. {hint}"
        )
    _refuse_system(flag, path)
    if path.exists() and not os.access(path, os.W_OK):
        raise InvalidInput(f"{flag}: cannot write {path}: permission denied")
    _writable_dir(flag, path.parent, path)
    return path


def output_dir(flag: str, text: str) -> Path:
    """Check (and create) a directory the command will write files into; absolute path.

    Raises:
        InvalidInput: an existing file; a file on the way; a kernel file system; or a
            directory the process cannot write in.
    """
    path = Path(text).expanduser().absolute()
    if path.exists() and not path.is_dir():
        raise InvalidInput(f"{flag}: {path} is a file; give a directory")
    _refuse_system(flag, path)
    _writable_dir(flag, path, path)
    return path


def save_figure(fig, path: Path) -> Path:  # noqa: ANN001 - a matplotlib Figure
    """Write ``fig`` to ``path`` in the format of its suffix, through the Agg canvas."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    fig.savefig(path, format=path.suffix.lstrip(".").lower())
    return path


def versions() -> dict[str, str | None]:
    """The versions of graspopt, Pinocchio and CasADi (installed distributions; None if absent)."""
    from .. import __version__

    def dist(name: str) -> str | None:
        try:
            return metadata.version(name)
        except metadata.PackageNotFoundError:
            return None

    loaded = sys.modules.get("pinocchio")
    pinocchio = getattr(loaded, "__version__", None) or dist("pin") or dist("pinocchio")
    return {"graspopt_version": __version__, "pinocchio_version": pinocchio, "casadi_version": dist("casadi")}


def print_json(data: dict) -> None:
    """Print ``data`` as one JSON line on stdout, with :func:`versions` first."""
    sys.stdout.write(json.dumps({**versions(), **data}) + "\n")
