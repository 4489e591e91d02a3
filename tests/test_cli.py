"""The command line: exit codes, messages without tracebacks, the trace file."""
import subprocess
import sys

import numpy as np

from helpers import PROGRAMS
from spel.trace import read_csv


def spel(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "spel", *map(str, args)], capture_output=True, text=True, cwd=cwd)


def test_run_paper_program_writes_the_trace(tmp_path):
    out = tmp_path / "paper.csv"
    r = spel("run", PROGRAMS / "paper_ecp.prg", "--trace", out)
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines() == ["contact at P1", "edge done", "arc done"]
    assert "cycle time" in r.stderr and "3 motions" in r.stderr
    d = read_csv(out)
    with open(out) as f:
        assert f.readline().strip().split(",")[:14] == "t,line,j1,j2,j3,j4,j5,j6,x,y,z,u,v,w".split(",")
    assert d["t"][0] == 0 and d["line"][0] == 0
    # last sample = end state: back at P1 (240, 200, 200, 0, 0, 180)
    assert np.allclose([d[c][-1] for c in "xyzuvw"], [240, 200, 200, 0, 0, 180], atol=1e-4)


def test_syntax_error_exit_1_with_position(tmp_path):
    p = tmp_path / "bad.prg"
    p.write_text("Function main\n  Print \"a\" \"b\"\nFend\n")
    r = spel("run", p)
    assert r.returncode == 1
    assert f"{p}:2:13: error 3000:" in r.stderr
    assert "Traceback" not in r.stderr


def test_runtime_error_exit_1_with_line(tmp_path):
    p = tmp_path / "far.prg"
    p.write_text("Function main\n  Motor On\n  Go XY(5000, 0, 0, 0, 0, 0)\nFend\n")
    r = spel("run", p)
    assert r.returncode == 1
    assert f"{p}:3:" in r.stderr and "error 4010" in r.stderr
    assert "Traceback" not in r.stderr


def test_bad_command_line_exit_2():
    assert spel("run").returncode == 2
    assert spel("frobnicate").returncode == 2
    assert spel("run", PROGRAMS / "paper_ecp.prg", "--dt", "0").returncode == 2


def test_unknown_robot_is_an_error_not_a_traceback():
    r = spel("run", PROGRAMS / "paper_ecp.prg", "--robot", "nosuch")
    assert r.returncode == 1 and "error 2201" in r.stderr


def test_a_reader_that_stops_early_ends_the_run_quietly(tmp_path):
    """``spel run P | head -1``: once the pipe's reader is gone the run stops as SIGPIPE would (141), with no
    internal-error report (the output is far larger than a pipe's buffer, so the writer must meet the close)."""
    prg = tmp_path / "many.prg"
    prg.write_text('Function main\n Integer i\n For i = 1 To 200000\n  Print "line ", i\n Next\nFend\n')
    p = subprocess.Popen([sys.executable, "-m", "spel", "run", str(prg)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline() == "line 1\n"
    p.stdout.close()
    err = p.stderr.read()
    assert p.wait(timeout=60) == 141 and "internal error" not in err and "Traceback" not in err
