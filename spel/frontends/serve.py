"""``spel serve``: the emulator as a virtual RC+ controller over TCP (Remote Ethernet).

Loopback only unless ``--host`` says otherwise; the protocol has only a password, so do not expose it.
Program output (``Print`` in a ``$Start``-ed program) goes to stdout; the log goes to stderr.
"""
from __future__ import annotations

import asyncio
import logging
import signal
import sys

from .run import bad_dt


def add_parser(sub):
    p = sub.add_parser("serve", help="act as a virtual controller for RC+ Remote Ethernet clients (TCP)")
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1, loopback only)")
    p.add_argument("--port", type=int, default=5000, help="TCP port (default 5000; 0 picks a free one)")
    p.add_argument("--password", default="", help="the $Login password (default: none, any password logs in)")
    p.add_argument("--robot", default="cx4", help="robot id (cx4, gx8, ur5) or a .toml/.urdf file (default cx4)")
    p.add_argument("--project", help="program folder or .prg file whose main/main1.. $Start runs")
    p.add_argument("--points", help="point file (.pts) to load")
    p.add_argument("--dt", type=float, default=0.001, help="sample period in seconds (default 0.001)")
    p.add_argument("--realtime", action="store_true", help="pace motions to wall time")
    p.add_argument("--idle-timeout", type=float, default=600.0,
                   help="close a connection idle this many seconds (default 600; 0 = never)")
    p.add_argument("--trace", help="record the robot's motion and write the trace (CSV) here on exit")
    p.add_argument("--verbose", "-v", action="store_true", help="log every request")
    p.set_defaults(func=serve)


def build_controller(args, out=None):
    """The Console and RemoteController that ``args`` describe (also used by the tests)."""
    from pathlib import Path

    from ..console import Console
    from ..points import read_pts
    from ..project import default_points_file, load_program
    from ..remote.controller import RemoteController

    program, base_dir, pts = None, None, Path(args.points) if args.points else None
    if args.project:
        program, files = load_program([args.project])
        base_dir = files[0].parent
        pts = pts or default_points_file(files[0])
    console = Console(robot=args.robot, program=program, dt=args.dt, record=bool(args.trace))
    console.interp.base_dir = base_dir
    if pts is not None:
        console.ctl.load_points(read_pts(pts))
    _warm_up()
    return RemoteController(console, password=args.password, realtime=args.realtime, program_out=out,
                            base_dir=base_dir)


def _warm_up():
    """Build the statement parser now, not on the first request (it takes about a second)."""
    from ..syntax.parser import parse_statements

    parse_statements("Print 1\n", "<warm-up>")


def serve(args) -> int:
    from ..errors import SpelError
    from ..remote.server import RemoteServer

    logging.basicConfig(stream=sys.stderr, level=logging.DEBUG if args.verbose else logging.INFO,
                        format="spel serve: %(message)s")
    if bad_dt(args):
        return 2
    if not 0 <= args.port <= 65535:
        print("spel: --port must be in 0-65535", file=sys.stderr)
        return 2
    try:
        controller = build_controller(args)
    except SpelError as e:
        print(e.format(), file=sys.stderr)
        return 1
    server = RemoteServer(controller, args.host, args.port, idle_timeout=args.idle_timeout)

    async def main():
        stop = asyncio.Event()
        loop = asyncio.get_running_loop()
        for sig in (signal.SIGINT, signal.SIGTERM):  # a clean stop: the trace is written, programs end
            try:
                loop.add_signal_handler(sig, stop.set)
            except (NotImplementedError, RuntimeError, ValueError):  # pragma: no cover - not on this platform
                pass
        await server.start()
        serving = asyncio.ensure_future(server.serve_forever())
        await stop.wait()
        serving.cancel()
        print("spel serve: stopped", file=sys.stderr)

    status = 0
    try:
        asyncio.run(main())
    except KeyboardInterrupt:
        print("spel serve: stopped", file=sys.stderr)
    except OSError as e:
        print(f"spel serve: cannot listen on {args.host}:{args.port}: {e.strerror or e}", file=sys.stderr)
        status = 1
    finally:
        server.close()
        ctl = controller.ctl
        if args.trace and ctl.trace is not None:
            ctl.trace.write_csv(args.trace)
            print(f"spel serve: trace {args.trace} ({len(ctl.trace)} samples)", file=sys.stderr)
    return status
