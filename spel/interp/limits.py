"""The controller's capacity limits that a program can run into (reference §2, User's Guide), and their checks.

Array element limits are Epson's: a local array holds at most 2000 elements (200 if it is a String array), a
``Global Preserve`` array 4000 (400), a ``Global`` or module array 100000 (10000). ``a(ub)`` has ub+1 elements
per dimension. Exceeding a limit in a declaration or a ``Redim`` is error 2992 (a project number).
"""
from __future__ import annotations

from ..errors import SpelRuntimeError

#: kind -> (elements, elements of a String array)
ARRAY_LIMITS = {"local": (2000, 200), "preserve": (4000, 400), "global": (100000, 10000)}
_KIND_TEXT = {"local": "a local array", "preserve": "a Global Preserve array", "global": "a Global or module array"}


def check_array_size(name: str, typ: str, dims: tuple[int, ...], kind: str) -> None:
    """Raise 2992 if an array ``name`` of ``typ`` with upper bounds ``dims`` is larger than ``kind`` allows."""
    elements = 1
    for ub in dims:
        elements *= ub + 1
    limit = ARRAY_LIMITS[kind][1 if typ == "string" else 0]
    if elements > limit:
        what = " of Strings" if typ == "string" else ""
        raise SpelRuntimeError(2992, f"array {name} has {elements} elements: {_KIND_TEXT[kind]}{what} holds at "
                                     f"most {limit}")


def array_bound(value: float, name: str) -> int:
    """An array upper bound from an evaluated size expression (truncated like Epson's Integer conversion);
    an infinite or NaN size is an overflow (2243), never a Python error."""
    if value != value or value in (float("inf"), float("-inf")):
        raise SpelRuntimeError(2243, f"array {name}: the size {value} is not a finite number")
    return int(value)
