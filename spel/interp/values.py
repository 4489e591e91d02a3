"""SPEL+ value semantics: types and their ranges, conversions, truth, printing.

Python values stand for SPEL+ values: ``int`` (Byte..UInt64), :class:`Real` (a float rounded to single
precision, printed with 6 significant digits), ``float`` (Double, 14 digits), ``str`` (String, <= 255
characters), ``bool`` (Boolean; True is -1 in arithmetic), :class:`spel.points.Point`.
"""
from __future__ import annotations

import math
import struct

from ..errors import SpelRuntimeError
from ..points import Point, PointEdit

#: type -> (kind, low, high) for integer kinds
INT_RANGES = {
    "byte": (-128, 127), "ubyte": (0, 255), "short": (-32768, 32767), "integer": (-32768, 32767),
    "ushort": (0, 65535), "long": (-2**31, 2**31 - 1), "int32": (-2**31, 2**31 - 1), "uint32": (0, 2**32 - 1),
    "int64": (-2**63, 2**63 - 1), "uint64": (0, 2**64 - 1),
}
REAL_MAX = 3.40e38
DOUBLE_MAX = 1.79e308
MAX_STRING = 255


class Real(float):
    """A SPEL+ Real: single precision, printed with 6 significant digits."""

    __slots__ = ()


def to_real(x: float) -> Real:
    f = float(x)
    if math.isnan(f) or abs(f) > REAL_MAX:
        raise SpelRuntimeError(2243, f"Overflow: {f:g} does not fit in a Real")
    return Real(struct.unpack("f", struct.pack("f", f))[0])


def default_value(typ: str):
    if typ in INT_RANGES:
        return 0
    if typ == "real":
        return Real(0.0)
    if typ == "double":
        return 0.0
    if typ == "string":
        return ""
    if typ == "boolean":
        return False
    raise SpelRuntimeError(2252, f"unknown type {typ}")


def number(v, what: str = "value"):
    """A numeric value of ``v`` (Booleans are 0 / -1); strings and points are a type mismatch (2252)."""
    if isinstance(v, bool):
        return -1 if v else 0
    if isinstance(v, (int, float)):
        return v
    raise SpelRuntimeError(2252, f"Type mismatch: {what} must be a number, got {type_name(v)}")


def bit_number(v) -> int:
    """An I/O bit number, 0-65535 (else 2263)."""
    k = int(number(v, "a bit number"))
    if k < 0 or k > 65535:
        raise SpelRuntimeError(2263, f"output number {k} out of range")
    return k


def type_name(v) -> str:
    if isinstance(v, bool):
        return "Boolean"
    if isinstance(v, int):
        return "Integer"
    if isinstance(v, Real):
        return "Real"
    if isinstance(v, float):
        return "Double"
    if isinstance(v, str):
        return "String"
    if isinstance(v, Point):
        return "Point"
    if isinstance(v, PointEdit):
        return "point offset"
    return type(v).__name__


def coerce(typ: str, v):
    """``v`` converted to a variable of type ``typ`` (assignment rules), or a SpelRuntimeError."""
    if typ in INT_RANGES:
        x = number(v)
        if isinstance(x, float):
            if math.isnan(x) or math.isinf(x):
                raise SpelRuntimeError(2243, f"Overflow: {x} does not fit in {typ.capitalize()}")
            x = int(math.floor(x + 0.5)) if x >= 0 else -int(math.floor(-x + 0.5))  # round half away from 0
        lo, hi = INT_RANGES[typ]
        if x < lo or x > hi:
            raise SpelRuntimeError(2243, f"Overflow: {x} does not fit in {typ.capitalize()} ({lo} to {hi})")
        return x
    if typ == "real":
        return to_real(number(v))
    if typ == "double":
        x = float(number(v))
        if math.isinf(x) or math.isnan(x):
            raise SpelRuntimeError(2243, f"Overflow: {x} does not fit in a Double")
        return x
    if typ == "string":
        if not isinstance(v, str):
            raise SpelRuntimeError(2252, f"Type mismatch: cannot assign {type_name(v)} to a String")
        if len(v) > MAX_STRING:
            raise SpelRuntimeError(2370, f"String longer than {MAX_STRING} characters ({len(v)})")
        return v
    if typ == "boolean":
        if isinstance(v, bool):
            return v
        return number(v) != 0
    raise SpelRuntimeError(2252, f"unknown type {typ}")


def truth(v) -> bool:
    if isinstance(v, bool):
        return v
    if isinstance(v, (int, float)):
        return v != 0
    raise SpelRuntimeError(2252, f"Type mismatch: a condition must be a number or Boolean, got {type_name(v)}")


def format_number(v) -> str:
    """How Print shows a number: integers plainly, Reals with 6 and Doubles with 14 significant digits."""
    if isinstance(v, bool):
        return "True" if v else "False"
    if isinstance(v, int):
        return str(v)
    digits = 6 if isinstance(v, Real) else 14
    if v == 0:
        return "0"
    text = f"{v:.{digits}g}"
    if "e" in text:
        mant, exp = text.split("e")
        if "." in mant:
            mant = mant.rstrip("0").rstrip(".")
        return f"{mant}E{int(exp):+03d}"
    return text


def format_value(v) -> str:
    if isinstance(v, str):
        return v
    if isinstance(v, Point):
        return v.format_xy()
    return format_number(v)
