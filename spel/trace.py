"""The joint trajectory of a run (trace): one row per sample at fixed dt.

Columns (a contract other tools rely on): ``t`` (s), ``line`` (source line of the statement that produced the
sample; 0 for the start state), ``j1..jN`` (deg, mm for prismatic joints), ``x, y, z, u, v, w`` (mm, deg: pose
of the Tool in force at that sample, robot coordinates, Epson's U/V/W). The first row is the start state, the
last the end state. Time stamps are exact multiples of dt (t = k * dt, k an integer).
"""
from __future__ import annotations

import io
import os
import tempfile
from pathlib import Path

import numpy as np


def trace_columns(njoints: int) -> list[str]:
    return ["t", "line"] + [f"j{i + 1}" for i in range(njoints)] + ["x", "y", "z", "u", "v", "w"]


class TraceRecorder:
    """Collects samples in chunks: ticks (int), line (int), joints (N, n) and poses (N, 6)."""

    def __init__(self, njoints: int, dt: float):
        self.n = njoints
        self.dt = dt
        self._ticks: list[np.ndarray] = []
        self._lines: list[np.ndarray] = []
        self._q: list[np.ndarray] = []
        self._pose: list[np.ndarray] = []
        self.last_tick = -1

    def append(self, ticks, line, q, pose):
        ticks = np.asarray(ticks, dtype=np.int64)
        if len(ticks) == 0:
            return
        self._ticks.append(ticks)
        self._lines.append(np.full(len(ticks), int(line), dtype=np.int64) if np.isscalar(line) else np.asarray(line))
        self._q.append(np.asarray(q, dtype=np.float64).reshape(len(ticks), self.n))
        self._pose.append(np.asarray(pose, dtype=np.float64).reshape(len(ticks), 6))
        self.last_tick = int(ticks[-1])

    def hold(self, to_tick: int, line: int, q, pose):
        """Samples from the last recorded tick + 1 up to ``to_tick`` holding joints ``q``."""
        if to_tick <= self.last_tick:
            return
        ticks = np.arange(self.last_tick + 1, to_tick + 1)
        self.append(ticks, line, np.broadcast_to(q, (len(ticks), self.n)), np.broadcast_to(pose, (len(ticks), 6)))

    def arrays(self):
        """(t, line, q, pose) as whole arrays."""
        if not self._ticks:
            return np.zeros(0), np.zeros(0, np.int64), np.zeros((0, self.n)), np.zeros((0, 6))
        ticks = np.concatenate(self._ticks)
        return (ticks * self.dt, np.concatenate(self._lines), np.concatenate(self._q), np.concatenate(self._pose))

    def __len__(self):
        return sum(len(t) for t in self._ticks)

    def write_csv(self, path: str | Path, decimals: int = 6):
        """Write the trace as CSV atomically (temporary file in the same folder, then rename)."""
        t, line, q, pose = self.arrays()
        write_csv_atomic(path, trace_columns(self.n), t, line, q, pose, decimals)


def write_text_atomic(path, text: str, encoding: str = "utf-8"):
    """Write ``text`` to ``path`` atomically: a temporary file in the same folder, then a rename."""
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=directory)
    try:
        with os.fdopen(fd, "w", encoding=encoding, newline="\n") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def write_csv_atomic(path, columns, t, line, q, pose, decimals=6):
    buf = io.StringIO()
    buf.write(",".join(columns) + "\n")
    if len(t):
        data = np.column_stack([t, q, pose])
        fmt = f"%.{decimals}f"
        body = np.char.mod(fmt, np.round(data, decimals) + 0.0)
        tcol = np.char.mod("%.6f", t)
        rows = [",".join([tc, str(int(ln))] + list(r[1:])) for tc, ln, r in zip(tcol, line, body)]
        buf.write("\n".join(rows) + "\n")
    write_text_atomic(path, buf.getvalue(), encoding="ascii")


def read_csv(path: str | Path) -> dict[str, np.ndarray]:
    """A CSV trace as {column: array}."""
    with open(path, encoding="ascii") as f:
        header = f.readline().strip().split(",")
        data = np.loadtxt(f, delimiter=",", ndmin=2)
    if data.size == 0:
        return {c: np.zeros(0) for c in header}
    return {c: data[:, i] for i, c in enumerate(header)}
