"""Fuzzing: mutated SPEL+ programs must give SPEL+ errors, never Python exceptions, hangs or tracebacks.

Seeds are the programs in programs/ and the snippets below; hypothesis deletes, duplicates, swaps and cuts
lines, inserts junk bytes (NUL, invalid UTF-8), and unbalances quotes and parentheses. Each case is parsed
(what ``spel check`` does) and run (what ``spel run`` does) in-process with small step and time limits.

The CI-sized run uses ``SPEL_FUZZ_EXAMPLES`` cases per test (default 150); a long local run:
``SPEL_FUZZ_EXAMPLES=20000 python -m pytest tests/test_fuzz.py``.
"""
from __future__ import annotations

import io
import os

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from helpers import PROGRAMS
from spel.controller import Controller
from spel.errors import SpelError
from spel.interp.interpreter import Interpreter
from spel.interp.program import Program
from spel.kinematics.robot import load_robot
from spel.syntax.parser import parse_preprocessed
from spel.syntax.preprocess import Preprocessor, decode_source

EXAMPLES = int(os.environ.get("SPEL_FUZZ_EXAMPLES", "150"))

SNIPPETS = [
    b"Function main\n  Integer i\n  For i = 1 To 3\n    Print i\n  Next\nFend\n",
    b"Function main\n  Motor On\n  Go XY(300, 0, 300, 0, 0, 180)\n  Move XY(300, 100, 300, 0, 0, 180)\n"
    b"  Arc3 XY(350, 50, 300, 0, 0, 180), XY(300, 0, 300, 0, 0, 180)\nFend\n",
    b"Function main\n  OnErr GoTo h\n  Integer a\n  a = 1 / 0\n  Exit Function\nh:\n  Print Err\n  EResume Next\nFend\n",
    b"#define N 3\nGlobal Integer g(N)\nFunction main\n  Select g(1)\n    Case 0\n      Print \"zero\"\n"
    b"    Default\n      Print \"x\"\n  Send\n  Do While g(0) < 2\n    g(0) = g(0) + 1\n  Loop\nFend\n",
    b"Function main\n  String s$\n  s$ = Left$(\"abcdef\", 3) + Chr$(65)\n  If Len(s$) = 4 Then Print s$ Else Print \"no\"\nFend\n",
    b"Function f(ByRef x As Integer) As Integer\n  x = x + 1\n  f = x * 2\nFend\nFunction main\n  Integer v\n"
    b"  Print f(v)\n  Call f(v)\n  Print v\nFend\n",
]


def _seeds() -> list[bytes]:
    seeds = list(SNIPPETS)
    for p in sorted(PROGRAMS.rglob("*.prg")):
        seeds.append(p.read_bytes())
    return seeds


SEEDS = _seeds()
JUNK = [b"\x00", b"\xff\xfe", b"\xc3\x28", b'"', b"(", b")", b"!", b"'", b"#", b":", b";", b",", b"&H", b"/",
        b"\t", b"\r", b"EndIf", b"Next", b"Fend", b"Function", b"1e999", b"99999999999999999999", b"P1000",
        b"\xe6\x8a\x93", b"Go", b"Loop", b"GoTo", b"Wait 1", b"Xqt"]


@st.composite
def mutated_program(draw) -> bytes:
    return draw(mutated_lines(draw(st.sampled_from(SEEDS)).split(b"\n")))


@st.composite
def mutated_lines(draw, lines: list[bytes]) -> bytes:
    """1-4 mutations of ``lines`` (delete, duplicate, swap, cut, junk bytes, a stray quote or parenthesis)."""
    lines = list(lines)
    for _ in range(draw(st.integers(1, 4))):
        if not lines:
            lines = [b""]
        op = draw(st.sampled_from(["delete", "duplicate", "swap", "cut", "junk", "quote", "paren"]))
        i = draw(st.integers(0, len(lines) - 1))
        line = lines[i]
        if op == "delete":
            del lines[i]
        elif op == "duplicate":
            lines.insert(i, line)
        elif op == "swap":
            j = draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
        elif op == "cut":
            k = draw(st.integers(0, len(line)))
            lines[i] = line[:k]
        elif op == "junk":
            k = draw(st.integers(0, len(line)))
            junk = draw(st.sampled_from(JUNK) | st.binary(min_size=1, max_size=4))
            lines[i] = line[:k] + junk + line[k:]
        elif op == "quote":
            lines[i] = line + b' "'
        else:
            lines[i] = line.replace(b")", b"", 1) if b")" in line else line + b"("
    return b"\n".join(lines)


def _parse(data: bytes):
    pre = Preprocessor().run_text(decode_source(data), "fuzz.prg", PROGRAMS)
    return Program.build([parse_preprocessed(pre, "fuzz.prg")])


def _run(program):
    ctl = Controller(load_robot("cx4"), dt=0.01)
    interp = Interpreter(program, ctl, out=io.StringIO(), inp=io.StringIO("1\n2\n"), max_steps=5000, max_time=20.0)
    if "main" not in program.functions:
        return
    interp.run("main")


FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@FUZZ
@given(mutated_program())
def test_mutated_programs_only_raise_spel_errors(data):
    try:
        program = _parse(data)
    except SpelError:
        return
    try:
        _run(program)
    except SpelError:
        pass


@pytest.mark.parametrize("data", SEEDS[:len(SNIPPETS)])
def test_seed_snippets_run_cleanly(data):
    _run(_parse(data))
