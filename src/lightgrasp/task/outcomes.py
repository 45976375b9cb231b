"""Typed outcomes of one pick attempt and the task's own errors."""

from __future__ import annotations

from enum import StrEnum

from lightgrasp.errors import LightgraspError


class Outcome(StrEnum):
    """How an attempt ended (paper section 2.3 for the fault outcomes)."""

    DELIVERED = "delivered"
    ITEM_ABSENT = "item_absent"
    UNREACHABLE = "unreachable"  # "no possible solutions"
    GRASP_FAILED = "grasp_failed"
    CAMERA_FAULT = "camera_fault"  # halt, maintenance required
    CRITICAL_ERROR = "critical_error"  # human intervention
    EMERGENCY_STOP = "emergency_stop"

    @property
    def halts(self) -> bool:
        """True for outcomes after which the robot must not move again."""
        return self in (Outcome.CAMERA_FAULT, Outcome.CRITICAL_ERROR, Outcome.EMERGENCY_STOP)


class State(StrEnum):
    """States of the pick-and-place state machine, in their usual order."""

    DETECT_FAR = "detect_far"
    ALIGN_BASE = "align_base"
    DETECT_NEAR = "detect_near"
    PLAN_GRASP = "plan_grasp"
    APPROACH = "approach"
    GRASP = "grasp"
    LIFT = "lift"
    CARRY = "carry"
    PLACE = "place"
    RETURN = "return"
    DONE = "done"
    FAULT = "fault"


class TaskFault(LightgraspError):
    """Raised inside the state machine to end an attempt with ``outcome``."""

    def __init__(self, outcome: Outcome, reason: str) -> None:
        super().__init__(f"{outcome.value}: {reason}")
        self.outcome = outcome
        self.reason = reason


class UnsafeCommandError(LightgraspError):
    """The motion gate refused a command (outside the envelope, limits or speeds)."""
