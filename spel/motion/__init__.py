"""Motion planners, one per kind of path, behind one dispatch table.

``PLANNERS`` maps a SPEL+ motion command (lower case) to its planner ``f(MotionRequest) -> Trajectory``.
A new motion command adds its planner module and one line here.
"""
from __future__ import annotations

from .base import MotionRequest, Speeds, Target, Trajectory
from .cartesian import plan_cartesian
from .ptp import plan_ptp

PLANNERS = {
    "go": plan_ptp,
    "move": plan_cartesian,
    "arc": plan_cartesian,
    "arc3": plan_cartesian,
}

#: Commands that accept the ECP modifier (docs/semantics.md, "ECP").
ECP_COMMANDS = {"move", "arc", "arc3", "jump3cp", "cvmove"}

__all__ = ["PLANNERS", "ECP_COMMANDS", "MotionRequest", "Speeds", "Target", "Trajectory"]
