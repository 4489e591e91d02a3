"""``spel check``: parse and statically check programs and point files."""
from __future__ import annotations

from pathlib import Path

from ..errors import SpelError, SpelSyntaxError


def add_parser(sub):
    p = sub.add_parser("check", help="parse and statically check programs and point files")
    p.add_argument("files", nargs="+")
    p.set_defaults(func=check)


def check(args) -> int:
    from ..interp.program import Program
    from ..points import read_pts
    from ..syntax.parser import parse_file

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
            print(e.format())
            status = 1
    if modules and status == 0:
        try:
            Program.build(modules)
        except SpelSyntaxError as e:
            print(e.format())
            status = 1
    return status
