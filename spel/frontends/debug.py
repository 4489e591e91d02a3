"""``spel debug``: run a program under the step-through debugger (:mod:`spel.debugger.repl`)."""
from __future__ import annotations

import sys

from ..errors import SpelError
from .run import add_run_options, bad_dt, open_run_session


def add_parser(sub):
    p = sub.add_parser("debug", help="step through a program: breakpoints, step, next, walk, print, !statement",
                       description="Starts stopped before the first statement; type help for the commands.")
    add_run_options(p)
    p.add_argument("-c", "--command", action="append", default=[], metavar="CMD",
                   help="a debugger command to run at the first stop (repeatable)")
    p.set_defaults(func=debug)


def debug(args) -> int:
    from ..debugger.repl import Debugger

    if bad_dt(args):
        return 2

    def session():
        return open_run_session(args, out=sys.stdout, inp=sys.stdin).interpreter

    try:
        interp = session()
    except SpelError as e:
        print(e.format(), file=sys.stderr)
        return 1
    dbg = Debugger(interp, stdin=sys.stdin, stdout=sys.stdout,
                   commands=args.command, restart=session)
    return dbg.run(args.function)

