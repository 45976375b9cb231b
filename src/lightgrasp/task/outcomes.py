"""Typed outcomes of one pick attempt and the task's own errors."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from lightgrasp.errors import InputError, LightgraspError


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
    RECOVER = "recover"


class MotionFailure(StrEnum):
    """Why a motion command did not complete (``MotionResult.reason`` of the devices)."""

    CONTACT = "contact"
    PROTECTIVE_STOP = "protective_stop"
    EMERGENCY_STOP = "emergency_stop"
    NO_IK = "no_ik"
    HALTED = "halted"  # a halt (any source) interrupted the motion
    OTHER = "other"  # anything else a driver reports (timeouts, lost connections...)

    @classmethod
    def of(cls, reason: str) -> MotionFailure:
        try:
            return cls(reason)
        except ValueError:
            return cls.OTHER

    @property
    def outcome(self) -> Outcome:
        """The attempt's outcome for this failure (the task gives HALTED the outcome the
        halt stands for)."""
        if self is MotionFailure.NO_IK:
            return Outcome.UNREACHABLE
        if self is MotionFailure.OTHER:
            return Outcome.CRITICAL_ERROR
        return Outcome.EMERGENCY_STOP


class Refusal(StrEnum):
    """Why the motion gate refused a command."""

    HALTED = "halted"  # after a halt nothing moves
    SPEED = "speed"  # speed / acceleration not positive or above the limits
    JOINT_LIMITS = "joint_limits"
    ENVELOPE = "envelope"
    BAD_TARGET = "bad_target"  # not 6 finite joint values

    @property
    def outcome(self) -> Outcome:
        """Targets the arm cannot take are unreachable; a speed above the limits is a
        configuration error (human intervention); a halt keeps the halt's outcome."""
        if self is Refusal.SPEED:
            return Outcome.CRITICAL_ERROR
        if self is Refusal.HALTED:
            return Outcome.EMERGENCY_STOP
        return Outcome.UNREACHABLE


@dataclass(frozen=True)
class Ended:
    """What a state returns to end the attempt: its outcome and why."""

    outcome: Outcome
    reason: str = ""


class TaskFault(LightgraspError):
    """Raised inside the state machine to end an attempt with ``outcome``."""

    def __init__(self, outcome: Outcome, reason: str) -> None:
        super().__init__(f"{outcome.value}: {reason}")
        self.outcome = outcome
        self.reason = reason


class UnsafeCommandError(LightgraspError):
    """The motion gate refused a command (outside the envelope, limits or speeds)."""

    def __init__(self, why: str, refusal: Refusal = Refusal.ENVELOPE) -> None:
        super().__init__(why)
        self.refusal = refusal


class ValueRangeError(InputError):
    """A sensor value or a value computed from one (depth, grasp point, joint reading or
    solution) outside its permissible range: fallback 4 (retry, then critical_error)."""
