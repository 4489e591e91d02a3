"""What ``spel debug`` and ``spel shell`` share at the terminal: the tty test, the readline history, and reading one
input line (queued commands first, echoed; a pipe echoed too, so a piped session reads like a typed one)."""
from __future__ import annotations

import os

HISTORY_FILE = "~/.spel_history"


def isatty(f) -> bool:
    try:
        return bool(f.isatty())
    except (AttributeError, ValueError):
        return False


def load_history():
    try:
        import readline

        readline.read_history_file(os.path.expanduser(HISTORY_FILE))
    except (ImportError, OSError):
        pass


def save_history(enabled: bool):
    """Write the readline history when ``enabled``."""
    if not enabled:
        return
    try:
        import readline

        readline.set_history_length(1000)
        readline.write_history_file(os.path.expanduser(HISTORY_FILE))
    except (ImportError, OSError):
        pass


def read_line(prompt: str, queue: list, tty: bool, stdin, stdout) -> str | None:
    """The next input line without its terminator; None at end of input."""
    if queue:
        line = queue.pop(0)
        stdout.write(prompt + line + "\n")
        return line
    if tty:
        try:
            return input(prompt)
        except EOFError:
            stdout.write("\n")
            return None
    stdout.write(prompt)
    stdout.flush()
    line = stdin.readline()
    if not line:
        stdout.write("\n")
        return None
    line = line.rstrip("\r\n")
    stdout.write(line + "\n")
    return line
