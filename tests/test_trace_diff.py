"""``spel diff``: exit codes, the first differing sample, the per-column summary, tolerances."""
import contextlib
import io

import numpy as np

from spel.cli import main as spel_main
from spel.tracetools.diff import Tolerances, compare, deviation
from test_trace_formats import hand_made_recorder


def spel(*argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = spel_main([str(a) for a in argv])
    return status, out.getvalue(), err.getvalue()


def edit_csv(src, dst, row, column, value=None, drop_last=False):
    lines = src.read_text().splitlines()
    header = lines[0].split(",")
    if value is not None:
        fields = lines[row + 1].split(",")
        fields[header.index(column)] = value
        lines[row + 1] = ",".join(fields)
    if drop_last:
        lines = lines[:-1]
    dst.write_text("\n".join(lines) + "\n")


def test_identical_traces_exit_0(tmp_path):
    a = tmp_path / "a.csv"
    hand_made_recorder().write_csv(a)
    status, out, _ = spel("diff", a, a)
    assert status == 0
    assert out.startswith("traces equal within tolerance") and "6 samples" in out


def test_perturbed_sample_is_named_with_time_line_column_and_both_values(tmp_path):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    hand_made_recorder().write_csv(a)
    edit_csv(a, b, row=4, column="j2", value="-3.999000")  # j2 is -4 at sample 4 (t 0.04, line 7)
    status, out, _ = spel("diff", a, b)
    assert status == 1
    first = out.splitlines()[0]
    assert "sample 4 (t = 0.040000 s, line 7), column j2" in first
    assert f"{a} -4.000000, {b} -3.999000" in first
    assert "deviation 0.001 deg > tolerance 1e-05 deg" in first
    # the summary: one row per column, the over-tolerance one marked
    j2 = next(ln for ln in out.splitlines() if ln.strip().startswith("j2 "))
    assert j2.rstrip().endswith("*") and "0.001" in j2
    j1 = next(ln for ln in out.splitlines() if ln.strip().startswith("j1 "))
    assert not j1.rstrip().endswith("*")
    # within a looser tolerance the traces are equal
    assert spel("diff", a, b, "--tol-joint", "0.002")[0] == 0
    assert spel("diff", a, b, "--tol-joint", "0.0009")[0] == 1


def test_first_difference_is_the_earliest_sample_over_all_columns(tmp_path):
    a, b, c = tmp_path / "a.csv", tmp_path / "b.csv", tmp_path / "c.csv"
    hand_made_recorder().write_csv(a)
    edit_csv(a, b, row=5, column="j1", value="3.5")
    edit_csv(b, c, row=2, column="x", value="10.5")  # x at sample 2 is earlier than j1 at sample 5
    status, out, _ = spel("diff", a, c, "--tol-pos", "0.1")
    assert status == 1 and "sample 2 (t = 0.020000 s, line 4), column x" in out.splitlines()[0]
    status, out, _ = spel("diff", a, c, "--tol-pos", "1")
    assert status == 1 and "sample 5 (t = 0.050000 s, line 8), column j1" in out.splitlines()[0]


def test_a_shorter_trace_differs_where_it_ends(tmp_path):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    hand_made_recorder().write_csv(a)
    edit_csv(a, b, 0, "t", drop_last=True)
    status, out, _ = spel("diff", a, b)
    assert status == 1
    assert f"{b} ends after 5 samples" in out and "(6 vs 5 samples)" in out and "sample 5 (t = 0.050000 s" in out


def test_time_tolerance(tmp_path):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    hand_made_recorder().write_csv(a)
    edit_csv(a, b, row=3, column="t", value="0.030004")
    assert spel("diff", a, b)[0] == 1
    assert "column t" in spel("diff", a, b)[1].splitlines()[0]
    assert spel("diff", a, b, "--tol-time", "1e-5")[0] == 0


def test_angles_compare_modulo_360_and_line_exactly(tmp_path):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    hand_made_recorder().write_csv(a)
    edit_csv(a, b, row=1, column="w", value="-180.000000")  # 180 and -180 deg are one orientation
    assert spel("diff", a, b)[0] == 0
    edit_csv(a, b, row=1, column="line", value="5")
    status, out, _ = spel("diff", a, b, "--tol-joint", "100", "--tol-pos", "100")
    assert status == 1 and "column line" in out.splitlines()[0]
    assert np.allclose(deviation("rotation", [179.0, -170.0], [-179.0, 170.0]), [2.0, 20.0])


def test_formats_compare_on_their_common_columns(tmp_path):
    a, b = tmp_path / "a.csv", tmp_path / "b.npz"
    rec = hand_made_recorder()
    rec.write_csv(a)
    log = tmp_path / "log.csv"
    assert spel("convert", a, b)[0] == 0 and spel("convert", a, log, "--trace-format", "epson")[0] == 0
    assert spel("diff", a, b)[0] == 0
    status, out, _ = spel("diff", a, log)
    assert status == 0 and "columns not compared" in out and f"{log} only: tcp_speed" in out


def test_unreadable_file_is_exit_2_without_traceback(tmp_path):
    a = tmp_path / "a.csv"
    hand_made_recorder().write_csv(a)
    status, _, err = spel("diff", a, tmp_path / "nope.csv")
    assert status == 2 and "error 3005" in err and "Traceback" not in err
    assert spel("diff", a, a, "--tol-pos", "-1")[0] == 2


def test_compare_on_plain_dicts():
    a = {"t": np.array([0.0, 0.1]), "j1": np.array([1.0, 2.0])}
    b = {"t": np.array([0.0, 0.1]), "j1": np.array([1.0, 2.5])}
    res = compare(a, b, Tolerances(joint=0.1))
    assert not res.equal and res.first.index == 1 and res.first.column == "j1"
    assert res.first.a == 1.0 + 1.0 and res.first.b == 2.5
    assert compare(a, b, Tolerances(joint=0.6)).equal


def test_different_sample_periods_are_pointed_out(tmp_path):
    from test_golden import run_to_trace
    from helpers import PROGRAMS

    a, b = tmp_path / "a.npz", tmp_path / "b.npz"
    run_to_trace(PROGRAMS / "paper_ecp.prg", a, "cx4", 0.05)
    run_to_trace(PROGRAMS / "paper_ecp.prg", b, "cx4", 0.02)
    status, out, _ = spel("diff", a, b)
    assert status == 1
    assert "column t" in out.splitlines()[0] and "sample 1 (t = 0.050000 s" in out.splitlines()[0]
    assert "the sample periods differ" in out and "0.05 s" in out and "0.02 s" in out
