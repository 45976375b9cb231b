"""The real-path fault campaign: the real drivers (ur_rtde adapter, Robotiq URCap
client, MiR REST client) and the real task against the device doubles, with a fault
injected mid-pick. ``lightgrasp hw faults`` prints the table.

Doubles: :mod:`lightgrasp.hardware.rtde_double` (controller at 127.0.0.1), the URCap
socket and MiR REST servers of :mod:`lightgrasp.hardware.loopback`, and the recorded
replay frames as the camera. Every case must end with the arm stopped (not moving,
the halt latched), the base paused with no mission left in its queue, no motion command
to any device after the halt, and the outcome in the event log.
"""

from __future__ import annotations

import io
import tempfile
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from lightgrasp.config.hardware import default_hardware_config_path
from lightgrasp.hardware.loopback import (
    MiREmulator,
    RobotiqEmulator,
    loopback_config,
    start_mir,
    start_robotiq,
)

REPLAY = default_hardware_config_path().parents[1] / "tests" / "fixtures" / "replay"
HOST = "127.0.0.1"


@dataclass
class Doubles:
    """The started doubles and the hardware YAML pointing at them."""

    controller: Any
    urcap: RobotiqEmulator
    mir: MiREmulator
    config: Path
    camera: Any


@contextmanager
def doubles(*, time_scale: float = 0.05, object_width_mm: float = 60.0) -> Iterator[Doubles]:
    """Start every double; the arm and base start where the replay was recorded."""
    from lightgrasp.config.robot import load_robot_config
    from lightgrasp.hardware.cameras import ReplayCamera
    from lightgrasp.hardware.rtde_double import FakeController, install
    from lightgrasp.kinematics import arm_from_config

    camera = ReplayCamera(REPLAY)
    q0, base0 = camera.initial_state()
    configs = default_hardware_config_path().parent
    model = arm_from_config(load_robot_config(configs / "robot.yaml").arm)
    ctl = FakeController(model, q0, time_scale=time_scale)
    rq = RobotiqEmulator(object_width_mm=object_width_mm, motion_s=0.01)
    mir = MiREmulator(drive_s=0.05)
    if base0 is not None:
        mir.x, mir.y = base0.x, base0.y
    with install(ctl, HOST), start_robotiq(rq) as rs, start_mir(mir) as ms:
        cfg = loopback_config(rs.port, ms.port, replay_folder=str(REPLAY))
        cfg["camera"] = {"type": "realsense"}  # replaced by the replay camera below
        cfg["base"]["poll_s"] = 0.01
        for key in ("robot_config", "task_config", "world_config", "items_config"):
            cfg[key] = str(configs / (key.split("_")[0] + ".yaml"))
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "doubles.yaml"
            path.write_text(yaml.safe_dump(cfg), encoding="utf-8")
            yield Doubles(ctl, rq, mir, path, camera)


def build_on_doubles(d: Doubles, stream: Any = None) -> Any:
    """A real run (disarmed) on the doubles."""
    from lightgrasp.task.real import build_run

    return build_run(
        d.config,
        dry_run=False,
        stream=stream if stream is not None else io.StringIO(),
        perception="mask_files",
        camera=d.camera,
    )


@dataclass(frozen=True)
class CaseResult:
    case: str
    outcome: str
    halted: bool
    arm_stopped: bool
    stop_sent: str
    base_paused: bool
    commands_after_halt: int
    logged: bool

    @property
    def ok(self) -> bool:
        return (self.halted and self.arm_stopped and self.base_paused and self.logged
                and self.commands_after_halt == 0)  # fmt: skip


def _when(cond: Callable[[], bool], action: Callable[[], None], delay_s: float = 0.0) -> None:
    """Run ``action`` (in a thread) ``delay_s`` after ``cond()`` first holds."""

    def watch() -> None:
        deadline = time.monotonic() + 30.0
        while not cond() and time.monotonic() < deadline:
            time.sleep(0.001)
        time.sleep(delay_s)
        action()

    threading.Thread(target=watch, daemon=True).start()


def _moving(d: Doubles, kind: str) -> Callable[[], bool]:
    return lambda: d.controller.moving() and d.controller._kind == kind


def _closing(d: Doubles) -> bool:
    return any("POS 255" in r for r in d.urcap.requests)


def _inject(case: str, d: Doubles, run: Any) -> None:
    from lightgrasp.task.real import halt

    ctl, rq, mir = d.controller, d.urcap, d.mir
    plan: dict[str, tuple[Callable[[], bool], Callable[[], None]]] = {
        "STOP mid moveJ": (_moving(d, "moveJ"), lambda: halt(run, "operator stop")),
        "STOP mid moveL": (_moving(d, "moveL"), lambda: halt(run, "operator stop")),
        "arm connection dropped": (_moving(d, "moveL"), lambda: ctl.inject("disconnect")),
        "gripper connection dropped": (lambda: _closing(d), lambda: setattr(rq, "mode", "drop")),
        "base connection dropped": (_moving(d, "moveL"),
                                    lambda: setattr(mir, "drop_requests", 3)),
        "gripper fault": (lambda: _closing(d), lambda: setattr(rq, "flt", 14)),
        "MiR e-stop": (_moving(d, "moveL"), lambda: setattr(mir, "estop", True)),
        "UR protective stop": (_moving(d, "moveL"), lambda: ctl.inject("protective_stop")),
        "UR safeguard stop": (_moving(d, "moveL"), lambda: ctl.inject("safeguard_stop")),
    }  # fmt: skip
    cond, action = plan[case]
    _when(cond, action, 0.005)


CASES = (
    "STOP mid moveJ",
    "STOP mid moveL",
    "arm connection dropped",
    "gripper connection dropped",
    "base connection dropped",
    "gripper fault",
    "MiR e-stop",
    "UR protective stop",
    "UR safeguard stop",
)


def _commands_after(d: Doubles, t_halt: float, t_stop_end: float) -> int:
    arm = [n for n in d.controller.commands(t_halt) if n in ("moveJ", "moveL", "setTcp")]
    return (
        len(arm)
        + sum(1 for t, m in d.mir.post_times if t > t_halt)
        + len([t for t in d.urcap.move_times if t > t_halt])
    )


def run_case(case: str, item: str = "soup_can") -> CaseResult:
    """One pick on fresh doubles with ``case`` injected; the checks of the module doc."""
    from lightgrasp.task.real import enable, prepare, run_item

    with doubles() as d:
        run = build_on_doubles(d)
        halts: list[float] = []
        run.task.arm.on_halt.insert(0, lambda reason: halts.append(time.monotonic()))
        try:
            enable(run)
            if case == "STOP mid moveJ":  # from a parked pose: the long moveJ of prepare
                d.controller._q0 = d.controller._q1 = d.controller.q() + 0.5
            _inject(case, d, run)
            outcome = "delivered"
            try:
                prepare(run)
                outcome = run_item(run, item).outcome.value
            except Exception as exc:  # noqa: BLE001 - a device error in prepare halts too
                from lightgrasp.task.real import halt

                halt(run, f"prepare failed: {exc}")
                outcome = "critical_error"
            time.sleep(0.05)  # anything still in flight lands before counting
            t_halt = halts[0] if halts else float("inf")
            mir = d.mir
            active = [e for e in mir.queue.values() if e["state"] in ("Pending", "Executing")]
            stops = [n for n in d.controller.commands(t_halt - 1e-3) if n in ("stopJ", "stopL")]
            return CaseResult(
                case=case,
                outcome=outcome,
                halted=bool(halts) and run.task.arm.halted is not None,
                arm_stopped=not d.controller.moving(),
                stop_sent=(stops[0] if stops else "none")
                + ("" if d.controller.connected else " (link down)"),
                base_paused=(mir.state_id == 4 or mir.estop) and not active,
                commands_after_halt=_commands_after(d, t_halt, t_halt),
                logged=any(e["kind"] in ("outcome", "halt") for e in run.log.events),
            )
        finally:
            run.close()


def campaign(cases: tuple[str, ...] = CASES) -> list[CaseResult]:
    return [run_case(c) for c in cases]


def stop_latency(runs: int = 100, *, seed: int = 0) -> list[float]:
    """STOP -> stopJ / stopL received by the controller double (seconds), ``runs``
    times: an asynchronous moveJ or moveL (alternating) watched by the UR adapter, a
    halt from another thread at a random moment of the move."""
    import numpy as np

    from lightgrasp.config.hardware import load_hardware_config
    from lightgrasp.config.robot import load_robot_config
    from lightgrasp.hardware.rtde_double import FakeController, install
    from lightgrasp.hardware.ur import URArm
    from lightgrasp.kinematics import arm_from_config, forward

    rng = np.random.default_rng(seed)
    model = arm_from_config(load_robot_config().arm)
    cfg = load_hardware_config().arm
    q0 = np.radians([0.0, -90.0, -120.0, 30.0, 90.0, 180.0])
    out: list[float] = []
    for k in range(runs):
        ctl = FakeController(model, q0)
        with install(ctl, cfg.host):
            arm = URArm.connect(cfg, model)
            kind = "stopJ" if k % 2 == 0 else "stopL"
            t_halt: list[float] = []

            def stop_now(arm: URArm = arm, t_halt: list[float] = t_halt) -> None:
                t_halt.append(time.monotonic())
                arm.halt("STOP")

            threading.Timer(float(rng.uniform(0.02, 0.12)), stop_now).start()
            if kind == "stopJ":
                arm.move_j(q0 + 0.3, speed=0.5, acceleration=1.0)
            else:
                T = forward(q0, model)
                T[2, 3] -= 0.05
                arm.move_l(T, speed=0.1, acceleration=0.5)
            t_stop = ctl.first(kind)
            if t_stop is None or not t_halt:
                raise RuntimeError(f"run {k}: no {kind} received")
            out.append(t_stop - t_halt[0])
    return out


def table(results: list[CaseResult]) -> str:
    """A Markdown table of the campaign."""
    head = ("| case | outcome | arm stopped | stop sent | base paused | "
            "commands after halt | logged | ok |")  # fmt: skip
    rows = [head, "|" + "---|" * 8]
    for r in results:
        rows.append(
            f"| {r.case} | {r.outcome} | {'yes' if r.arm_stopped and r.halted else 'NO'} | "
            f"{r.stop_sent} | {'yes' if r.base_paused else 'NO'} | {r.commands_after_halt} | "
            f"{'yes' if r.logged else 'NO'} | {'ok' if r.ok else 'FAIL'} |"
        )
    return "\n".join(rows)
