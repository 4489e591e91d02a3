"""Control flow that is not an error: these derive from BaseException so ``except SpelError`` and
``except Exception`` never swallow them."""
from __future__ import annotations


class ControlFlow(BaseException):
    pass


class GotoSignal(ControlFlow):
    def __init__(self, label: str):
        self.label = label.lower()


class ReturnSignal(ControlFlow):
    """``Return`` (end of a GoSub)."""


class ExitFunction(ControlFlow):
    pass


class ExitFor(ControlFlow):
    pass


class ExitDo(ControlFlow):
    pass


class ResumeSignal(ControlFlow):
    """``EResume [Next | label]`` leaving an error handler: mode "retry", "next" or "label"."""

    def __init__(self, mode: str, label: str | None = None):
        self.mode = mode
        self.label = label


class TaskQuit(ControlFlow):
    """The task was ended (Quit, or the program stops)."""
