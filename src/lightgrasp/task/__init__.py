"""The pick-and-pack task: state machine, motion gate, perceivers, event log."""

from lightgrasp.task.build import build_task
from lightgrasp.task.events import EventLog, write_jsonl
from lightgrasp.task.gate import GatedArm
from lightgrasp.task.halt import HaltSwitch
from lightgrasp.task.outcomes import (
    MotionFailure,
    Outcome,
    Refusal,
    State,
    TaskFault,
    UnsafeCommandError,
)
from lightgrasp.task.perceivers import ItemNotFoundError, ItemObservation, OraclePerceiver
from lightgrasp.task.pick import AttemptResult, PickAndPlace
from lightgrasp.task.site import Site

__all__ = [
    "AttemptResult",
    "EventLog",
    "GatedArm",
    "HaltSwitch",
    "ItemNotFoundError",
    "ItemObservation",
    "MotionFailure",
    "OraclePerceiver",
    "Outcome",
    "PickAndPlace",
    "Refusal",
    "Site",
    "State",
    "TaskFault",
    "UnsafeCommandError",
    "build_task",
    "write_jsonl",
]
