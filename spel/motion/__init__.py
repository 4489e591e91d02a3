"""Motion planners, one per kind of path, behind one dispatch table.

``PLANNERS`` maps a SPEL+ motion command (lower case) to its planner ``f(MotionRequest) -> Trajectory``.
A new motion command adds its planner module and one line here. ``BLEND_KIND`` says which motions blend with
CP On: consecutive CP motions blend, and so do consecutive PTP motions; CP to PTP always stops first. Pass
always hands over before its last point and blends only with another Pass (any other motion stops first).
"""
from __future__ import annotations

from .base import MotionRequest, Speeds, Target, Trajectory
from .cartesian import plan_cartesian
from .composite import plan_jump, plan_jump3, plan_pass
from .curve import plan_curve
from .ptp import plan_ptp

PLANNERS = {
    "go": plan_ptp,
    "bgo": plan_ptp,
    "tgo": plan_ptp,
    "move": plan_cartesian,
    "bmove": plan_cartesian,
    "tmove": plan_cartesian,
    "arc": plan_cartesian,
    "arc3": plan_cartesian,
    "jump": plan_jump,
    "jump3": plan_jump3,
    "jump3cp": plan_jump3,
    "pass": plan_pass,
    "cvmove": plan_curve,
}

BLEND_KIND = {"go": "ptp", "bgo": "ptp", "tgo": "ptp", "jump": "ptp", "pass": "pass",
              "move": "cp", "bmove": "cp", "tmove": "cp", "arc": "cp", "arc3": "cp", "jump3": "cp",
              "jump3cp": "cp", "cvmove": "cp"}

#: Commands that accept the ECP modifier (docs/semantics.md, "ECP").
ECP_COMMANDS = {"move", "arc", "arc3", "jump3cp", "cvmove"}

__all__ = ["PLANNERS", "BLEND_KIND", "ECP_COMMANDS", "MotionRequest", "Speeds", "Target", "Trajectory"]
