"""Loading a project: program files (a .prg, several, or a folder), points and the robot, ready to run.

Point files load in this order (the first found wins): ``--points FILE``; ``<program>.pts`` beside the first
program; ``Points.pts`` or ``robot1.pts`` beside it (file names compared without case, as on Windows).
"""
from __future__ import annotations

import sys
from dataclasses import dataclass, field
from pathlib import Path

from .controller import Controller
from .errors import SpelError, SpelSyntaxError
from .interp.interpreter import Interpreter
from .interp.program import Program
from .kinematics.robot import load_robot
from .points import read_pts
from .syntax.parser import parse_file
from .syntax.preprocess import find_file_nocase


def program_files(paths: list[str | Path]) -> list[Path]:
    files: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            files.extend(sorted(q for q in p.iterdir() if q.suffix.lower() == ".prg"))
        else:
            files.append(p)
    return files


def default_points_file(program: Path) -> Path | None:
    for name in (program.with_suffix(".pts").name, "Points.pts", "robot1.pts"):
        found = find_file_nocase(program.parent, name)
        if found is not None and found.is_file():
            return found
    return None


@dataclass
class Session:
    program: Program
    controller: Controller
    interpreter: Interpreter
    files: list[Path] = field(default_factory=list)
    points_file: Path | None = None


def load_program(paths) -> tuple[Program, list[Path]]:
    files = program_files(paths)
    if not files:
        raise SpelSyntaxError("no program files given", None, number=3005)
    return Program.build([parse_file(f) for f in files]), files


def open_session(paths, robot: str = "cx4", points: str | None = None, dt: float = 0.001, out=None, inp=None,
                 record: bool = True, **limits) -> Session:
    program, files = load_program(paths)
    ctl = Controller(load_robot(robot), dt=dt, record=record)
    pts = Path(points) if points else default_points_file(files[0])
    if pts is not None:
        ctl.load_points(read_pts(pts))
    interp = Interpreter(program, ctl, out=out or sys.stdout, inp=inp, **limits)
    interp.base_dir = files[0].parent
    return Session(program, ctl, interp, files, pts)


__all__ = ["open_session", "load_program", "Session", "SpelError"]
