"""Golden traces: every program in programs/ (a .prg, or a folder holding a project) is run through ``spel run``
at a coarse dt and its trace compared with the checked-in one under tests/golden/, with ``spel diff`` semantics
(default tolerances: 1e-5 deg, 1e-5 mm; line and context columns exact); what it prints (stdout, then the error
line if it stops with one) is compared with ``<name>.out``.

``pytest --update-golden`` rewrites them after a deliberate change (review ``git diff tests/golden`` before
committing). A program without a golden trace gets one written on its first run (the test then skips).
CASES gives a program its robot and dt where the defaults (cx4, 0.01 s) do not fit.
"""
import contextlib
import io

import pytest

from helpers import PROGRAMS, ROOT
from spel.cli import main as spel_main
from spel.tracetools.diff import compare
from spel.tracetools.formats import read_trace

GOLDEN = ROOT / "tests" / "golden"
DEFAULT = dict(robot="cx4", dt=0.01)
CASES = {"paper_ecp": dict(robot="cx4", dt=0.01), "motion_gx8_pick": dict(robot="gx8", dt=0.01),
         "motion_cx4_frames": dict(robot="cx4", dt=0.01)}
UPDATE_HINT = "\n(a deliberate change? rewrite with: python -m pytest tests/test_golden.py --update-golden)"


def programs() -> dict:
    """{name: path}: each programs/*.prg, and each folder of programs/ that holds .prg files."""
    found = {p.stem: p for p in PROGRAMS.glob("*.prg")}
    found.update({d.name: d for d in PROGRAMS.iterdir() if d.is_dir() and any(d.glob("*.prg"))})
    return found


def run_to_trace(path, out, robot, dt, fmt=None):
    """``spel run`` in-process, with ``--verify-every 1`` (every planned sample through Pinocchio too); returns
    (exit status, stdout, stderr)."""
    argv = ["run", str(path), "--robot", robot, "--dt", str(dt), "--trace", str(out), "--verify-every", "1"]
    if fmt:
        argv += ["--trace-format", fmt]
    so, se = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(so), contextlib.redirect_stderr(se):
        status = spel_main(argv)
    return status, so.getvalue(), se.getvalue()


@pytest.mark.parametrize("name", sorted(programs()))
def test_golden_trace(name, tmp_path, update_golden):
    opts = {**DEFAULT, **CASES.get(name, {})}
    out = tmp_path / f"{name}.csv"
    status, stdout, err = run_to_trace(programs()[name], out, opts["robot"], opts["dt"])
    assert status in (0, 1), err  # 1: the program stops with a SPEL+ error; its trace up to there is golden
    golden, golden_out = GOLDEN / f"{name}.csv", GOLDEN / f"{name}.out"
    printed = stdout + (err.splitlines()[0] + "\n" if status == 1 else "")  # Print output, then the error
    if update_golden or not golden.exists() or not golden_out.exists():
        golden.write_bytes(out.read_bytes())
        golden_out.write_text(printed)
        pytest.skip(f"golden trace {golden.name} written")
    res = compare(read_trace(golden), read_trace(out))
    assert res.equal, res.format(f"golden/{golden.name}", "now") + UPDATE_HINT
    assert printed == golden_out.read_text(), f"output differs from golden/{golden_out.name}" + UPDATE_HINT


def test_every_golden_trace_has_its_program():
    stale = sorted(p.name for p in GOLDEN.iterdir() if p.stem not in programs())
    assert not stale, f"golden traces without a program in programs/: {stale} (delete them)"
