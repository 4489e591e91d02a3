"""Golden traces: each program in programs/ is run at a coarse dt and compared with its checked-in trace.

``pytest --update-golden`` rewrites them after a deliberate change (review the diff before committing).
"""
from pathlib import Path

import numpy as np
import pytest

from helpers import PROGRAMS, ROOT
from spel.project import open_session
from spel.trace import read_csv

GOLDEN = ROOT / "tests" / "golden"
CASES = {"paper_ecp": dict(robot="cx4", dt=0.01)}


@pytest.mark.parametrize("name", sorted(CASES))
def test_golden_trace(name, tmp_path, update_golden):
    opts = CASES[name]
    session = open_session([PROGRAMS / f"{name}.prg"], robot=opts["robot"], dt=opts["dt"], out=open("/dev/null", "w"))
    session.interpreter.run()
    out = tmp_path / f"{name}.csv"
    session.controller.trace.write_csv(out)
    golden = GOLDEN / f"{name}.csv"
    if update_golden or not golden.exists():
        golden.write_text(out.read_text())
        pytest.skip("golden trace written")
    a, b = read_csv(golden), read_csv(out)
    assert list(a) == list(b)
    assert len(a["t"]) == len(b["t"])
    for col in a:
        assert np.allclose(a[col], b[col], atol=1e-5), f"column {col} differs"
