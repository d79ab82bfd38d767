"""A minimal progress bar for long sweeps (continuation, tasks, studies).

It writes to stderr only when stderr is a terminal, so pipes, files and ``--json`` output stay
clean.
"""

from __future__ import annotations

import sys
from collections.abc import Callable

__all__ = ["progress_bar"]


def progress_bar(total: int, label: str, *, enabled: bool = True) -> Callable[[], None]:
    """A ``tick()`` to call once per finished item of ``total``; draws ``label [####  ] k/n``."""
    show = enabled and total > 0 and sys.stderr.isatty()
    done = 0

    def tick() -> None:
        nonlocal done
        done += 1
        if show:
            bar = "#" * int(30 * min(done, total) / total)
            sys.stderr.write(f"\r{label} [{bar:<30}] {done}/{total}")
            if done >= total:
                sys.stderr.write("\n")
            sys.stderr.flush()

    return tick
