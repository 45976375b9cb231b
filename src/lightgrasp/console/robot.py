"""The console on real devices (``--config``): built disarmed, prepared only on enable.

:func:`disarmed_real_backend` builds the devices and the task but sends nothing that
moves (no gripper activation, no arm or base motion); the returned ``enable`` runs when
the person at the console presses "enable robot": the driver's own enable when the run
or its gated arm offers one (``enable()``), then the preparation (gripper activation and
open, arm to the observe joints, base to the start).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from lightgrasp.console.session import Backend


def driver_enable(run: Any) -> Callable[[], None] | None:
    """The run's own ``enable()`` (or its gated arm's), if the driver layer has one."""
    for owner in (run, getattr(run.task, "arm", None)):
        fn = getattr(owner, "enable", None)
        if callable(fn):
            return fn
    return None


def disarmed_real_backend(
    config: str | Path | None, *, dry_run: bool = False
) -> tuple[Backend, Callable[[], None]]:
    """The devices of a hardware config, unprepared, and the hook that enables them."""
    from lightgrasp.task.real import build_run, prepare

    run = build_run(config, dry_run=dry_run)
    names = tuple(item.name for item in run.catalogue.items)
    backend = Backend(
        run.task, run.log, run.task.arm, names, run.devices.camera, run.devices.base,
        None, run.devices.close,
    )  # fmt: skip

    def enable() -> None:
        own = driver_enable(run)
        if own is not None:
            own()
        run.log.add("enable", by="console")
        prepare(run)

    return backend, enable
