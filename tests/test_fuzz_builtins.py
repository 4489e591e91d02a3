"""Every built-in function with arguments at the edges (issue 9): a SPEL+ error or a value, never a Python error.

Each function is called with 0-2 arguments from a vocabulary of edge values (zero, negatives, 255/256, huge and
tiny numbers, empty and plain strings, points) in one program whose OnErr handler resumes after each SPEL+
error; any other exception escapes and fails the test with the call that raised it. A wider local sweep (three
arguments, more values; 53768 calls when it was written) is ``SPEL_FUZZ_BUILTINS=wide``.
"""
from __future__ import annotations

import itertools
import os

import pytest

from helpers import run_source
from spel.interp.builtins import FUNCTIONS

WIDE = os.environ.get("SPEL_FUZZ_BUILTINS") == "wide"
VOCAB = ["0", "1", "-1", "256", "1E+20", "0.5", '""', '"abc"', "P1"] + (
    ["2", "255", "-1E+20", "1.7E+308", "Here", "10 ^ 300"] if WIDE else [])


def calls(name: str) -> list[str]:
    out = [name]
    for k in range(1, 4 if WIDE else 3):
        out += [f"{name}({', '.join(args)})" for args in itertools.product(VOCAB, repeat=k)]
    return out


@pytest.mark.parametrize("name", sorted(FUNCTIONS))
def test_builtin_with_edge_arguments_gives_spel_errors_only(name):
    lines = "\n".join(f"  Print {c}" for c in calls(name))
    src = ("Function main\n  P1 = XY(300, 0, 400, 0, -90, -90)\n  OnErr GoTo h\n" + lines +
           "\n  Exit Function\nh:\n  EResume Next\nFend\n")
    try:
        run_source(src, dt=0.01, max_steps=100_000, max_time=60)
    except Exception as exc:  # a SpelError that escapes the handler is fine; anything else names its call
        from spel.errors import SpelError

        if not isinstance(exc, SpelError):
            raise AssertionError(f"{name}: {type(exc).__name__}: {exc}") from exc
