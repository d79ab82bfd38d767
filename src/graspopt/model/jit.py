"""Compiled kernels (numba): built lazily, once per process, cached on disk where it can be.

Where the forward-kinematics and 16-line kernels import numba (the n-finger corner search of
:mod:`graspopt.contact.wrench_many` loads its own). A kernel is declared as a :class:`Kernel` (its Python
function, a factory of its one explicit signature, the plain-Python helpers it calls) and
compiled on its first call, under a lock, so that ``import graspopt`` and everything that does
not call a kernel never load numba (``tests/test_package.py``).

Compilation: ``nogil`` (threads may run a kernel at once; every kernel writes only into the
arrays its caller passes), ``error_model="numpy"`` (no kernel divides by zero: the callers
check), no ``fastmath`` (no fused multiply-add, no reassociation: a kernel computes the
operations of its Python source in their order, in IEEE double). The machine code is cached
(``cache=True``): next to the module in ``__pycache__``, else in ``NUMBA_CACHE_DIR`` if the
*user* set it, else numba's user-wide cache directory; where none is writable numba raises
RuntimeError at decoration and the kernel is compiled for this process only. Nothing here sets
an environment variable or any other process-wide state; numba's import adds no warning filter
once numpy is loaded (``tests/test_fast_paths.py``).

numba's cache of a function is invalidated when the file defining it changes, not when a
helper it calls from *another* file does. A kernel that calls helpers of other modules is
made by a factory that takes :func:`source_stamp` of those modules and refers to it: numba
hashes a function's closure values into its cache key, so an edit of a helper recompiles it.
"""

from __future__ import annotations

import hashlib
import os
import threading
from collections.abc import Callable, Sequence
from types import ModuleType
from typing import Any

__all__ = ["Kernel", "source_stamp"]

_LOCK = threading.RLock()


def _unlock_in_child() -> None:
    """After a fork, in the child: a lock another thread held for a compile is copied held; a new one."""
    global _LOCK
    _LOCK = threading.RLock()


if hasattr(os, "register_at_fork"):  # POSIX
    os.register_at_fork(after_in_child=_unlock_in_child)
_REGISTERED: set[int] = set()  # ids of the helpers registered with numba (register_jitable once each)


def source_stamp(modules: Sequence[ModuleType]) -> int:
    """A 63-bit hash of the source files of ``modules``: a closure value of a kernel that calls their helpers."""
    h = hashlib.sha256()
    for m in modules:
        with open(m.__file__, "rb") as f:  # type: ignore[arg-type]
            h.update(f.read())
    return int.from_bytes(h.digest()[:8], "little") >> 1


class Kernel:
    """A numba kernel compiled on its first call.

    Args:
        function: The kernel's Python source (plain Python; numba compiles it).
        signature: Returns the kernel's one numba signature (called with numba imported).
        helpers: Plain-Python functions the kernel calls (``numba.extending.register_jitable``;
            they stay callable from Python), each alone or as ``(function, "always")`` to be
            inlined into its callers' numba IR (else LLVM decides). A helper's attribute
            ``kernel_helpers`` (a tuple) names the helpers it calls itself: registered with it.
    """

    def __init__(
        self,
        function: Callable[..., Any],
        signature: Callable[[], Any],
        helpers: Sequence[Callable[..., Any] | tuple[Callable[..., Any], str]] = (),
    ) -> None:
        self.function = function
        self.signature = signature
        self.helpers = tuple(helpers)
        self._compiled: Callable[..., Any] | None = None

    def __call__(self, *args: Any) -> Any:  # noqa: ANN401 - the kernel's own result
        """Run the kernel (compiled, or loaded from the cache, on the first call)."""
        return (self._compiled or self.get())(*args)

    def get(self) -> Callable[..., Any]:
        """The compiled kernel (compiled, or loaded from the cache, on first use)."""
        if self._compiled is None:
            with _LOCK:
                if self._compiled is None:
                    self._compiled = self._compile()
        return self._compiled

    def _compile(self) -> Callable[..., Any]:
        import numba  # lazily: `import graspopt` and single calls that need no kernel never load it
        import numba.extending

        todo = list(self.helpers)
        while todo:  # a helper's own helpers (its ``kernel_helpers``) too: a caller need not know them
            entry = todo.pop()
            helper, inline = entry if isinstance(entry, tuple) else (entry, "never")
            if id(helper) not in _REGISTERED:  # each helper once: a cycle of kernel_helpers ends here
                numba.extending.register_jitable(inline=inline)(helper)
                _REGISTERED.add(id(helper))
                todo.extend(getattr(helper, "kernel_helpers", ()))
        options = {"nogil": True, "error_model": "numpy"}
        sig = self.signature()
        try:
            return numba.njit(sig, cache=True, **options)(self.function)
        except RuntimeError:  # no cache location is writable (read-only install and home): this process only
            return numba.njit(sig, cache=False, **options)(self.function)
