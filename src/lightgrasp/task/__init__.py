"""The pick-and-pack task: state machine, motion gate, perceivers, event log."""

from lightgrasp.task.events import EventLog, write_jsonl
from lightgrasp.task.gate import GatedArm
from lightgrasp.task.outcomes import Outcome, State, TaskFault, UnsafeCommandError
from lightgrasp.task.perceivers import ItemNotFoundError, ItemObservation, OraclePerceiver
from lightgrasp.task.pick import AttemptResult, PickAndPlace
from lightgrasp.task.site import Site

__all__ = [
    "AttemptResult",
    "EventLog",
    "GatedArm",
    "ItemNotFoundError",
    "ItemObservation",
    "OraclePerceiver",
    "Outcome",
    "PickAndPlace",
    "Site",
    "State",
    "TaskFault",
    "UnsafeCommandError",
    "write_jsonl",
]
