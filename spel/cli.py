"""Command line: ``spel run``, ``spel check``.

Exit codes: 0 success, 1 a SPEL+ error (syntax or runtime), 2 bad command-line use.
Errors print as ``FILE:LINE[:COL]: error NNNN: message``; a traceback means a bug of ours (``--debug`` shows it).
"""
from __future__ import annotations

import argparse
import sys
import traceback
from pathlib import Path

from .errors import SpelError

BUG_NOTE = "internal error: this is a bug in spel, please report it with the program that caused it"


def _add_run_options(p: argparse.ArgumentParser):
    p.add_argument("program", nargs="+", help="program file(s) (.prg) or a project folder")
    p.add_argument("--robot", default="cx4", help="robot id (cx4, gx8, ur5) or a .toml/.urdf file (default cx4)")
    p.add_argument("--function", default="main", help="function to start (default main)")
    p.add_argument("--points", help="point file (.pts) to load")
    p.add_argument("--dt", type=float, default=0.001, help="sample period in seconds (default 0.001)")
    p.add_argument("--max-time", type=float, default=3600.0, help="simulated time limit in s (default 3600)")
    p.add_argument("--max-steps", type=float, default=10_000_000, help="statement limit (default 10 million)")
    p.add_argument("--realtime", action="store_true", help="pace the simulated clock to wall time")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="spel", description="Emulator for Epson RC+ SPEL+ programs")
    parser.add_argument("--debug", action="store_true", help="show Python tracebacks of internal errors")
    sub = parser.add_subparsers(dest="cmd", required=True)
    run = sub.add_parser("run", help="run a program and write its joint trajectory")
    _add_run_options(run)
    run.add_argument("--trace", help="write the trace (CSV) to this file")
    check = sub.add_parser("check", help="parse and statically check programs and point files")
    check.add_argument("files", nargs="+")
    return parser


def cmd_run(args) -> int:
    from .interp.interpreter import run_in_big_stack
    from .project import open_session

    if args.dt <= 0 or args.dt > 1:
        print("spel: --dt must be in (0, 1] seconds", file=sys.stderr)
        return 2
    session = None
    status = 0
    try:
        session = open_session(args.program, robot=args.robot, points=args.points, dt=args.dt,
                               max_time=args.max_time, max_steps=args.max_steps, realtime=args.realtime)
        run_in_big_stack(session.interpreter.run, args.function)
    except SpelError as e:
        sys.stdout.flush()
        print(e.format(), file=sys.stderr)
        status = 1
    finally:
        if session is not None:
            ctl = session.controller
            if args.trace and ctl.trace is not None:
                ctl.trace.write_csv(args.trace)
            t = session.interpreter.sched.tick * ctl.dt
            print(f"spel: cycle time {t:.3f} s, {len(ctl.motions)} motion{'s' if len(ctl.motions) != 1 else ''}"
                  + (f", trace {args.trace} ({len(ctl.trace)} samples)" if args.trace and ctl.trace else ""),
                  file=sys.stderr)
    return status


def cmd_check(args) -> int:
    from .errors import SpelSyntaxError
    from .interp.program import Program
    from .points import read_pts
    from .syntax.parser import parse_file

    status = 0
    modules = []
    for f in args.files:
        path = Path(f)
        try:
            if path.suffix.lower() == ".pts":
                read_pts(path)
            else:
                modules.append(parse_file(path))
        except SpelError as e:
            print(e.format(), file=sys.stderr if False else sys.stdout)
            status = 1
    if modules and status == 0:
        try:
            Program.build(modules)
        except SpelSyntaxError as e:
            print(e.format())
            status = 1
    return status


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        if args.cmd == "run":
            return cmd_run(args)
        if args.cmd == "check":
            return cmd_check(args)
    except KeyboardInterrupt:
        print("spel: interrupted", file=sys.stderr)
        return 130
    except Exception:  # noqa: BLE001 - the one place a bug of ours may surface
        if args.debug:
            traceback.print_exc()
        else:
            print(f"spel: {BUG_NOTE} (run with --debug for the traceback)", file=sys.stderr)
        return 3
    return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
