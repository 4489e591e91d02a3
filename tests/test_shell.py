"""``spel shell`` (the Command Window) driven through stdin: statements run at once, state persists."""
import io
import subprocess
import sys
import textwrap

import numpy as np

from helpers import PROGRAMS
from spel.cli import main
from spel.console import Console
from spel.trace import read_csv


def shell(monkeypatch, capsys, script, *args):
    monkeypatch.setattr(sys, "stdin", io.StringIO(textwrap.dedent(script)))
    rc = main(["shell", *map(str, args)])
    return rc, capsys.readouterr().out


def test_points_tools_and_variables_persist(monkeypatch, capsys):
    rc, out = shell(monkeypatch, capsys, """\
        Motor On
        P1 = XY(300, 0, 400, 0, 90, 0)
        Go P1
        Print Here
        TLSet 1, XY(0, 0, 100, 0, 0, 0)
        Tool 1
        Print Here
        Integer k
        k = 41
        Print k + 1
        """)
    assert rc == 0
    lines = out.splitlines()
    assert lines[:3] == ["> Motor On", "> P1 = XY(300, 0, 400, 0, 90, 0)", "> Go P1"]
    assert lines[3] == "> Print Here" and lines[4].startswith("XY(300.000, 0.000, 400.000, 0.000, 90.000, 0.000) ")
    # V 90 turns the flange's Z axis onto robot +X: Tool 1 (100 mm along flange Z) sits 100 mm further in X
    assert lines[5:8] == ["> TLSet 1, XY(0, 0, 100, 0, 0, 0)", "> Tool 1", "> Print Here"]
    assert lines[8].startswith("XY(400.000, 0.000, 400.000, 0.000, 90.000, 0.000) ")
    assert lines[9:] == ["> Integer k", "> k = 41", "> Print k + 1", "42", "> "]


def test_a_block_reads_on_until_it_is_closed(monkeypatch, capsys):
    rc, out = shell(monkeypatch, capsys, "Integer i\nFor i = 1 To 3\nPrint i * 10\nNext\nPrint i\n")
    assert rc == 0
    assert "> For i = 1 To 3\n... Print i * 10\n... Next\n10\n20\n30\n> Print i\n4\n" in out


def test_errors_print_and_the_window_goes_on(monkeypatch, capsys):
    rc, out = shell(monkeypatch, capsys, """\
        Print 1 / 0
        Next
        Go XY(300, 0, 400, 0, 90, 0)
        Print "still here"
        """)
    assert rc == 1  # a statement failed
    assert "> Print 1 / 0\nerror 2242: Division by zero\n" in out
    assert "> Next\nerror 3001: Next without For\n" in out  # a closing word opens no block
    assert "error 2559:" in out  # Go with the motor off
    assert "> Print \"still here\"\nstill here\n" in out
    assert "Traceback" not in out


def test_points_file_commands_quit_and_trace(tmp_path, monkeypatch, capsys):
    trace = tmp_path / "s.csv"
    rc, out = shell(monkeypatch, capsys, "Go edge_start\nquit\nPrint \"never\"\n",
                    "--points", PROGRAMS / "paper_ecp.pts", "--trace", trace, "-c", "Motor On",
                    "-c", "Print CX(edge_start), \" \", CW(P1)")
    assert rc == 0
    assert out.startswith("> Motor On\n> Print CX(edge_start), \" \", CW(P1)\n240 180\n> Go edge_start\n> quit\n")
    assert "never" not in out
    d = read_csv(trace)
    assert np.allclose([d[c][-1] for c in "xyzuvw"], [240, 200, 200, 0, 0, 180], atol=1e-4)
    assert d["t"][-1] > 0


def test_where_and_plist(monkeypatch, capsys):
    rc, out = shell(monkeypatch, capsys, "Motor On\nP7 = XY(300, 0, 400, 0, 90, 0)\nGo P7\nWhere\nPList\n")
    lines = out.splitlines()
    where = lines[lines.index("> Where") + 1].split()
    assert where[:12] == ["X:", "300.000", "Y:", "0.000", "Z:", "400.000", "U:", "0.000", "V:", "90.000", "W:",
                          "0.000"] and where[-1] == "/0"
    assert lines[lines.index("> PList") + 1] == "P7 = XY(300.000, 0.000, 400.000, 0.000, 90.000, 0.000) /0"


def test_console_clock_follows_a_shared_controller():
    first = Console()
    first.execute("Motor On\nGo XY(300, 0, 400, 0, 90, 0)")
    end = first.ctl.tick
    assert end > 0
    second = Console(controller=first.ctl)  # a second window on the same robot starts at its clock
    second.execute("Go XY(300, 100, 400, 0, 90, 0)")
    t = first.ctl.trace.arrays()[0]
    assert np.all(np.diff(t) > 0)  # time never runs back in the trace
    assert first.ctl.tick > end


def test_piped_into_the_real_command():
    r = subprocess.run([sys.executable, "-m", "spel", "shell"], input="Real x\nx = 2.5\nPrint x * 2\n",
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout == "> Real x\n> x = 2.5\n> Print x * 2\n5\n> \n"
