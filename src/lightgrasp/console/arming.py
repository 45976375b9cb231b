"""The console's own armed flag: with real devices nothing moves before a person enables.

``Arming(require_enable=True)`` starts disarmed: the motion endpoints answer 409 until
``POST /api/enable`` (the page's "enable robot" control, after a confirmation). Enabling
runs ``on_enable`` first (with real devices: the driver's own enable when it has one,
then the preparation that moves the robot to its observe pose); if that fails the
console stays disarmed. A STOP or ``POST /api/disarm`` disarms again.
``require_enable=False`` (the simulation's default) is armed from the start.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

from lightgrasp.errors import LightgraspError

DISARMED_HINT = (
    "the robot is disarmed: press 'enable robot' on the console after checking the "
    "workspace (POST /api/enable with the token)"
)


class DisarmedError(LightgraspError):
    """A motion command while the console is disarmed (or enabling)."""


class Arming:
    """``disarmed`` -> ``enabling`` -> ``armed``; thread-safe."""

    def __init__(
        self, *, require_enable: bool, on_enable: Callable[[], None] | None = None
    ) -> None:
        self.require_enable = require_enable
        self._on_enable = on_enable
        self._lock = threading.Lock()
        self.state = "disarmed" if require_enable else "armed"
        self.error: str | None = None

    @property
    def armed(self) -> bool:
        return self.state == "armed"

    def check(self) -> None:
        """Raise :class:`DisarmedError` unless armed."""
        if self.state == "enabling":
            raise DisarmedError("the robot is being enabled: wait until it is armed")
        if self.state != "armed":
            raise DisarmedError(DISARMED_HINT)

    def enable(self) -> str:
        """Run the enable hook, then arm; the state is ``disarmed`` again if it fails."""
        with self._lock:
            if self.state == "armed":
                return self.state
            if self.state == "enabling":
                raise DisarmedError("the robot is already being enabled")
            self.state, self.error = "enabling", None
        try:
            if self._on_enable is not None:
                self._on_enable()
        except Exception as exc:
            with self._lock:
                self.state, self.error = "disarmed", f"{type(exc).__name__}: {exc}"
            raise
        with self._lock:
            if self.state == "enabling":  # a stop while enabling wins
                self.state = "armed"
            return self.state

    def disarm(self) -> None:
        """Disarm (a STOP, or the page's disarm); a no-op when enable is not required."""
        if self.require_enable:
            with self._lock:
                self.state = "disarmed"

    def snapshot(self) -> dict[str, Any]:
        return {"state": self.state, "require_enable": self.require_enable, "error": self.error}
