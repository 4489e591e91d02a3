"""Optional compiled kernels: numba, when it is installed and not turned off, else the numpy code paths.

A kernel is a plain Python function written in the subset numba compiles (loops over samples, scalars, arrays);
``kernel(fn)`` wraps it. ``k.compiled()`` is the compiled function, or None when kernels are off (then the caller
takes its numpy path, which stays the reference: tests/test_jit.py holds the two equal within 1e-9).

* numba is imported on the first use of a kernel, not at start-up (a program that never moves never pays for
  it); each kernel is compiled on its first call and cached on disk (numba's ``cache=True``), so only the first
  run after an install or a change of the kernel's source compiles.
* A kernel may call another kernel (a helper compiled with it); the Python fallback calls the helper's
  Python source.
* ``SPEL_JIT=0`` in the environment, or :func:`use_kernels` (False), turns the kernels off; numba missing or
  failing to import turns them off too. Kernels are compiled without fast-math: the same input gives the same
  bits on every run.
"""
from __future__ import annotations

import os
import types
from contextlib import contextmanager

_state = {"enabled": os.environ.get("SPEL_JIT", "1").strip().lower() not in ("0", "off", "no", "false"),
          "numba": None}


def _numba():
    """The numba module, or False when it cannot be imported (tried once)."""
    nb = _state["numba"]
    if nb is None:
        try:
            import numba as nb
        except Exception:  # not installed, or broken on this platform: the numpy paths run
            nb = False
        _state["numba"] = nb
    return nb


def available() -> bool:
    """Kernels are on and numba imports."""
    return bool(_state["enabled"] and _numba())


@contextmanager
def use_kernels(on: bool):
    """Turn the kernels on or off inside a ``with`` block (tests compare both paths)."""
    before = _state["enabled"]
    _state["enabled"] = bool(on)
    try:
        yield
    finally:
        _state["enabled"] = before


class Kernel:
    """A numba-compilable function, compiled lazily."""

    def __init__(self, fn):
        self.fn = fn
        self._compiled = None
        self.__doc__ = fn.__doc__
        self.__name__ = fn.__name__

    def compiled(self):
        """The compiled function, or None when kernels are off."""
        if not _state["enabled"]:
            return None
        c = self._compiled
        if c is None:
            nb = _numba()
            if not nb:
                return None
            c = self._compiled = nb.njit(cache=True, nogil=True, error_model="numpy")(self._with_compiled_callees())
        return c

    def _with_compiled_callees(self):
        """The function, with the kernels it calls seen as their compiled forms (numba calls compiled code
        only): the same code object over a copy of its module's globals."""
        fn = self.fn
        callees = {name: v for name in fn.__code__.co_names
                   if isinstance(v := fn.__globals__.get(name), Kernel)}
        if not callees:
            return fn
        g = dict(fn.__globals__)
        for name, k in callees.items():
            g[name] = k.compiled()
        out = types.FunctionType(fn.__code__, g, fn.__name__, fn.__defaults__, fn.__closure__)
        out.__qualname__, out.__module__, out.__doc__ = fn.__qualname__, fn.__module__, fn.__doc__
        return out

    def __call__(self, *args):
        """The compiled function when there is one, else the Python source itself (slow; for tests)."""
        c = self.compiled()
        return (c or self.fn)(*args)


def kernel(fn) -> Kernel:
    return Kernel(fn)
