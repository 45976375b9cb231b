"""The single halt path: every stop source calls :meth:`HaltSwitch.halt`.

Console STOP, the ROS stop service, Ctrl-C on the CLI, a gate refusal, a device fault and
the task's own halting outcomes all end here. A halt (first caller wins, thread-safe):

1. marks the gated arm halted, so every later command is refused (``Refusal.HALTED``);
2. records the reason, its source and the attempt outcome it stands for (logged once as
   a ``halt`` event);
3. stops the arm and the base.

Step 3 is done at once when the devices may be driven from any thread (the real
drivers: ``stopJ`` / ``stopL`` from the console thread is their intended use) or when
the caller is the thread that owns the devices. The simulator is not thread-safe: a
halt from another thread only sets the signal, which the simulated arm, gripper and
base poll between physics steps (``SimWorld.watch_halt``); they hold where they are and
report ``MotionResult(False, "halted")``. Nothing moves again until :meth:`HaltSwitch.reset`
(a real run's explicit reset) or a new switch (the console's reset rebuilds the world).
"""

from __future__ import annotations

import threading
from typing import Any

from lightgrasp.task.events import EventLog
from lightgrasp.task.gate import GatedArm
from lightgrasp.task.outcomes import Outcome


class HaltSwitch:
    """One per task: ``halt(reason)`` from any thread; ``is_set()`` for the devices."""

    def __init__(
        self, *, arm: GatedArm, base: Any, log: EventLog, thread_safe_devices: bool = True
    ) -> None:
        self._arm = arm
        self._base = base
        self._log = log
        self._thread_safe = thread_safe_devices
        self._owner = threading.get_ident()
        self._lock = threading.Lock()
        self._event = threading.Event()
        self.reason: str | None = None
        self.source: str | None = None
        self.outcome: Outcome | None = None

    def is_set(self) -> bool:
        return self._event.is_set()

    def halt(
        self, reason: str, *, outcome: Outcome = Outcome.EMERGENCY_STOP, source: str = "task"
    ) -> bool:
        """Halt now; True for the first call, False when already halted (its reason and
        outcome stay). ``outcome`` must be a halting one."""
        if not outcome.halts:
            raise ValueError(f"a halt must stand for a halting outcome, not {outcome.value}")
        here = threading.get_ident() == self._owner
        direct = self._thread_safe or here
        with self._lock:
            if self._event.is_set():
                first = False
            else:
                first = True
                self.reason, self.source, self.outcome = reason, source, outcome
                self._event.set()
                # thread-safe drivers latch their own halt too (stopJ / stopL at once)
                self._arm.halt(reason, stop=direct, source=source, outcome=outcome.value)
        if direct:
            self.stop_devices()
        return first

    def reset(self) -> None:
        """Clear the halt (the operator's explicit reset of a real run): the gate accepts
        commands again; the device's own latch is reset by its owner."""
        with self._lock:
            self._event.clear()
            self.reason = self.source = self.outcome = None
            self._arm.reset()

    def stop_devices(self) -> None:
        """Stop the arm and the base where they are (the devices' owner thread, or any
        thread for thread-safe drivers)."""
        self._arm.stop()
        stop = getattr(self._base, "stop", None)
        if stop is not None:
            stop()
