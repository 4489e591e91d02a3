"""Compiled kernels: the C extension ``_spel_kernels`` (csrc/_spel_kernels.c), when it is built and not turned
off; else the numpy code paths, which stay the reference (tests/test_native.py holds the two equal within 1e-9).

* ``pip install`` builds the extension where a C compiler is found (it is optional: without one the install
  goes on and spel runs its numpy paths, slower, same results within 1e-9). It is a top-level module, so a
  test run from a source tree finds the build that ``pip install`` made.
* A build made from another version of csrc/_spel_kernels.c than the one in the source tree next to this
  package (a working tree edited after its last install) is not used: the source's hash is compiled in.
* ``SPEL_NATIVE=0`` in the environment, or :func:`use_kernels` (False), turns the kernels off.

The wrappers that allocate outputs and call each kernel live with the code they stand for:
:mod:`spel.kinematics.kernels` and :mod:`spel.motion.kernels`.
"""
from __future__ import annotations

import hashlib
import os
import warnings
from contextlib import contextmanager
from pathlib import Path

_SOURCE = Path(__file__).resolve().parent.parent / "csrc" / "_spel_kernels.c"
_state = {"enabled": os.environ.get("SPEL_NATIVE", "1").strip().lower() not in ("0", "off", "no", "false"),
          "module": None, "why": ""}


def _load():
    """The extension module, or False when it is not built or not built from this source tree (tried once)."""
    mod = _state["module"]
    if mod is None:
        try:
            import _spel_kernels as mod
        except ImportError:
            mod, _state["why"] = False, "not built (no C compiler at install time?)"
        else:
            if _SOURCE.exists():
                digest = hashlib.sha256(_SOURCE.read_bytes()).hexdigest()[:16]
                if getattr(mod, "SOURCE_HASH", "") != digest:
                    warnings.warn(f"spel: the compiled kernels ({mod.__file__}) were built from another version of "
                                  f"{_SOURCE}: rebuild with `pip install .` (running the numpy paths)",
                                  RuntimeWarning, stacklevel=3)
                    mod, _state["why"] = False, "built from another version of the source"
        _state["module"] = mod
    return mod


def kernels():
    """The compiled kernels (a module), or None when they are off or not available."""
    if not _state["enabled"]:
        return None
    return _load() or None


def available() -> bool:
    """The compiled kernels are built (whether or not they are turned on)."""
    return bool(_load())


def status() -> str:
    """One line for ``spel --version``: whether the compiled kernels run, and why not."""
    if not available():
        return f"compiled kernels: not used ({_state['why']}); numpy paths"
    return "compiled kernels: on" if _state["enabled"] else "compiled kernels: off (SPEL_NATIVE=0); numpy paths"


@contextmanager
def use_kernels(on: bool):
    """Turn the kernels on or off inside a ``with`` block (tests compare both paths)."""
    before = _state["enabled"]
    _state["enabled"] = bool(on)
    try:
        yield
    finally:
        _state["enabled"] = before
