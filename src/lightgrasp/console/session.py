"""The console's session: one robot thread that owns the world (or the devices) and the
task, a snapshot of its state for the page to poll, and an immediate stop.

Thread model. MuJoCo data and the OpenGL context are not thread-safe, so *one* thread,
the robot thread, does everything that touches the simulator: building the world, the
picks (``PickAndPlace.run_item``, which steps the physics), rendering the live camera
view and reading the ground truth. HTTP handlers only read published snapshots (JPEG
bytes, item list, state dict) and put jobs in the robot thread's queue.

Stop. :meth:`ConsoleSession.stop` calls the task's one halt path
(``PickAndPlace.halt``, a :class:`~lightgrasp.task.halt.HaltSwitch`) from the HTTP
thread: every later arm command is refused and the base may not move. On real devices
the switch stops the arm and the base at once. The simulator is not thread-safe: its
arm, gripper and base poll the switch between physics steps, hold where they are and
report the motion as halted, which ends the attempt as an emergency stop ("operator
stop"); nothing moves afterwards until a reset (a new world and a new switch).
"""

from __future__ import annotations

import queue
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import Future
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lightgrasp.errors import InputError, LightgraspError
from lightgrasp.task import EventLog, GatedArm, PickAndPlace
from lightgrasp.task.pick import AttemptResult

STOP_REASON = "operator stop"
ITEMS_PUBLISH_S = 0.5  # wall seconds between shelf updates during a pick
LOG_TAIL = 80


class BusyError(LightgraspError):
    """A pick is already running (or the robot is stopped: reset first)."""


# ----------------------------------------------------------------------------- images
def encode_jpeg(rgb: np.ndarray, quality: int = 80) -> bytes:
    import cv2

    ok, buf = cv2.imencode(
        ".jpg", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, quality]
    )
    if not ok:
        raise InputError("could not encode the camera frame as JPEG")
    return buf.tobytes()


def annotate_masks(rgb: np.ndarray, masks: dict[str, np.ndarray]) -> np.ndarray:
    """Tint each mask, then draw its contour, PCA axes and min-area rectangle and name."""
    import cv2

    from lightgrasp.perception import draw_pose, estimate_pose

    out = rgb[:, :, ::-1].copy()  # BGR canvas
    palette = [(60, 180, 75), (230, 25, 75), (0, 130, 200), (245, 130, 48), (145, 30, 180)]
    for k, (name, mask) in enumerate(masks.items()):
        col = np.array(palette[k % len(palette)], dtype=float)
        out[mask] = (0.6 * out[mask] + 0.4 * col).astype(np.uint8)
        try:
            pose = estimate_pose(mask)
        except LightgraspError:
            continue
        out = draw_pose(out, pose, order="bgr")
        x, y = (int(v) for v in pose.centroid)
        cv2.putText(out, name, (x - 30, max(y - 30, 12)), cv2.FONT_HERSHEY_SIMPLEX, 0.4,
                    (255, 255, 255), 1, cv2.LINE_AA)  # fmt: skip
    return out[:, :, ::-1].copy()


def annotate_attempt(res: AttemptResult) -> np.ndarray | None:
    """The near frame with the item's contour, PCA axes and the grasp (RGB), or None."""
    from lightgrasp.task.real import annotated_image

    return annotated_image(res)


class TapCamera:
    """A camera that hands every frame the task captures to ``on_frame`` as well."""

    def __init__(self, camera: Any, on_frame: Callable[[Any], object]) -> None:
        self._camera = camera
        self._on_frame = on_frame

    def available(self, side: Any) -> bool:
        return bool(self._camera.available(side))

    def capture(self, side: Any = "left") -> Any:
        frame = self._camera.capture(side)
        self._on_frame(frame)
        return frame

    def __getattr__(self, name: str) -> Any:
        return getattr(self._camera, name)


# ----------------------------------------------------------------------------- backends
@dataclass
class Backend:
    """What the session drives: the task on top of a world or of real devices."""

    task: PickAndPlace
    log: EventLog
    gated: GatedArm
    items: tuple[str, ...]
    camera: Any
    base: Any
    world: Any = None  # SimWorld in simulation
    close: Callable[[], None] = field(default=lambda: None)

    @property
    def simulated(self) -> bool:
        return self.world is not None


def sim_backend(
    *,
    level: int = 1,
    seed: int = 0,
    items: Sequence[str] | None = None,
    perception: str = "oracle",
    catalogue: str | None = None,
) -> Backend:
    """A fresh simulated world with the shelf of ``level`` (seeded) and the task on top;
    ``catalogue``: an item YAML (default: the shipped one)."""
    from lightgrasp.bench.runner import make_sim_perceiver
    from lightgrasp.bench.simtask import build_sim_task
    from lightgrasp.config.items import load_item_catalogue
    from lightgrasp.config.robot import load_robot_config
    from lightgrasp.config.task import load_task_config
    from lightgrasp.config.world import load_world_config
    from lightgrasp.sim import make_scene

    robot_cfg, task_cfg = load_robot_config(None), load_task_config(None)
    world_cfg, items_cat = load_world_config(None), load_item_catalogue(catalogue)
    if level not in (1, 2, 3):
        raise InputError(f"--level must be 1, 2 or 3, got {level}")
    scene = make_scene(level, seed, items_cat, world_cfg, items=items)
    perceiver = make_sim_perceiver(perception, task_cfg)
    sim = build_sim_task(robot_cfg, task_cfg, world_cfg, items_cat, scene, perceiver=perceiver)
    w = sim.world
    return Backend(sim.task, sim.log, sim.gated, scene.names(), w.camera, w.base, w, w.close)


def real_backend(config: str | None, *, dry_run: bool = False) -> Backend:
    """The devices of a hardware config (``configs/robot-real.yaml``), prepared."""
    from lightgrasp.task.real import build_run, prepare

    run = build_run(config, dry_run=dry_run)
    prepare(run)
    names = tuple(item.name for item in run.catalogue.items)
    return Backend(
        run.task, run.log, run.task.arm, names, run.devices.camera, run.devices.base,
        None, run.devices.close,
    )  # fmt: skip


# ----------------------------------------------------------------------------- session
class ConsoleSession:
    """Owns the backend in its robot thread; every public method is thread-safe."""

    def __init__(self, make_backend: Callable[[], Backend]) -> None:
        self._make_backend = make_backend
        self._jobs: queue.Queue[tuple[str, Any]] = queue.Queue()
        self._lock = threading.Lock()  # guards the published snapshots below
        self._stop = threading.Event()
        self._ready = threading.Event()
        self._closed = False
        self._backend: Backend | None = None
        self._error: str | None = None
        self.status = "starting"  # starting | idle | running | stopping | stopped | halted
        self.current_item: str | None = None
        self.pending: list[str] = []
        self.results: list[dict[str, Any]] = []
        self._items: list[dict[str, Any]] = []
        self._live: tuple[bytes, float] | None = None
        self._near: tuple[bytes, float] | None = None
        self._render_wanted: Future[bytes] | None = None
        self._last_items = 0.0
        self.stop_latency_s: float | None = None
        self._stop_t: float | None = None
        self._thread = threading.Thread(target=self._loop, name="lightgrasp-robot", daemon=True)
        self._thread.start()

    # -------------------------------------------------------------- public, any thread
    def wait_ready(self, timeout: float = 60.0) -> None:
        if not self._ready.wait(timeout):
            raise LightgraspError(f"the console's world was not ready after {timeout:.0f} s")
        if self._error:
            raise LightgraspError(self._error)

    @property
    def items(self) -> tuple[str, ...]:
        return self._backend.items if self._backend else ()

    def check_item(self, name: str) -> str:
        if name not in self.items:
            raise InputError(f"unknown item {name!r}: the shelf has {', '.join(self.items)}")
        return name

    def pick(self, names: Sequence[str]) -> list[str]:
        """Queue an order (one or more items, picked in that order)."""
        names = [self.check_item(n) for n in names]
        if not names:
            raise InputError("the order is empty: give at least one item name")
        with self._lock:
            if self.status in ("stopped", "halted"):
                raise BusyError(f"the robot is {self.status}: reset it before the next pick")
            if self.status != "idle" or self.pending:  # running / stopping / starting
                raise BusyError(f"busy picking {self.current_item}: stop it or wait")
            self.pending = list(names)
            self.status = "running"
        self._jobs.put(("order", None))
        return names

    def stop(self) -> dict[str, Any]:
        """Stop all motion now: the gate refuses every command; motion halts between
        physics steps (sim) or by the devices' stop (real)."""
        b = self._backend
        with self._lock:
            self.pending = []
            self._stop_t = time.perf_counter()
            self._stop.set()
            was = self.status
            if self.status == "running":
                self.status = "stopping"  # the robot thread ends the attempt: "stopped"
            elif self.status == "idle":
                self.status = "stopped"
        if b is not None:
            # the one halt path: refuses every later command at once; stops real devices
            # now, simulated ones between their next physics steps
            b.task.halt(STOP_REASON, source="console")
            if b.simulated and was != "running":
                self._jobs.put(("halt", None))  # idle: stop the actuators in the robot thread
        return {"status": self.status, "was": was}

    def reset(self) -> None:
        """Rebuild the world (simulation only) and clear the stop."""
        if self._backend is not None and not self._backend.simulated:
            raise InputError("reset is only for the simulation: restart the console on hardware")
        with self._lock:
            if self.status in ("running", "stopping"):
                raise BusyError("a pick is running: stop it first")
            self.status = "starting"
        self._ready.clear()
        self._jobs.put(("reset", None))

    def live_jpeg(self, timeout: float = 3.0) -> tuple[bytes, float] | None:
        """A fresh frame when idle (rendered by the robot thread), else the latest one."""
        with self._lock:
            idle = self.status in ("idle", "stopped", "halted")
            fut = self._render_wanted
            if idle and fut is None:
                fut = self._render_wanted = Future()
                self._jobs.put(("render", fut))
        if idle and fut is not None:
            try:
                fut.result(timeout)
            except Exception:  # noqa: BLE001 - the latest frame is still served
                pass
        return self._live

    def near_jpeg(self) -> tuple[bytes, float] | None:
        return self._near

    def snapshot(self) -> dict[str, Any]:
        b = self._backend
        events = list(b.log.events[-LOG_TAIL:]) if b else []
        states = [e for e in events if e["kind"] == "state"]
        with self._lock:
            return {
                "status": self.status,
                "simulated": bool(b and b.simulated),
                "current_item": self.current_item,
                "state": states[-1]["state"]
                if states and self.status in ("running", "stopping")
                else None,
                "pending": list(self.pending),
                "results": list(self.results),
                "halted": b.gated.halted if b else None,
                "stop_latency_s": self.stop_latency_s,
                "error": self._error,
                "log": events,
                "log_total": len(b.log.events) if b else 0,
            }

    def item_list(self) -> list[dict[str, Any]]:
        with self._lock:
            return [dict(i) for i in self._items]

    def close(self) -> None:
        self._closed = True
        self._stop.set()
        self._jobs.put(("close", None))
        self._thread.join(timeout=10)

    # -------------------------------------------------------------- robot thread only
    def _loop(self) -> None:
        self._build()
        while not self._closed:
            try:
                kind, arg = self._jobs.get(timeout=1.0)
            except queue.Empty:
                continue
            try:
                if kind == "order":
                    self._run_order()
                elif kind == "render":
                    self._publish_live(arg)
                elif kind == "halt":
                    self._halt_now()
                elif kind == "reset":
                    self._teardown()
                    self._build()
            except Exception as exc:  # noqa: BLE001 - keep the console alive, show the error
                with self._lock:
                    self._error = f"{type(exc).__name__}: {exc}"
                    if self.status in ("running", "stopping"):
                        self.status = "halted"
                if isinstance(arg, Future) and not arg.done():
                    arg.set_exception(exc)
        self._teardown()

    def _build(self) -> None:
        try:
            b = self._make_backend()
        except Exception as exc:  # noqa: BLE001 - reported through wait_ready / state
            self._error = f"{type(exc).__name__}: {exc}"
            self._ready.set()
            return
        if b.world is not None:
            b.world.add_step_hook(self._on_step)
        b.task.camera = TapCamera(b.task.camera, self._publish_frame)
        self._backend = b
        self._stop.clear()
        with self._lock:
            self.status, self.current_item, self.pending, self.results = "idle", None, [], []
            self._near, self._error, self.stop_latency_s = None, None, None
        self._publish_items()
        self._publish_live(None)
        self._ready.set()

    def _teardown(self) -> None:
        b, self._backend = self._backend, None
        if b is not None:
            b.close()

    def _on_step(self, world: Any) -> None:
        """Physics step hook (robot thread, every 5 steps): the shelf's state; the stop
        latency (the devices hold from the first physics step after the halt)."""
        if self._stop.is_set():
            self._note_latency()
        if time.perf_counter() - self._last_items > ITEMS_PUBLISH_S:
            self._publish_items()

    def _note_latency(self) -> None:
        if self._stop_t is not None and self.stop_latency_s is None:
            self.stop_latency_s = time.perf_counter() - self._stop_t

    def _halt_now(self) -> None:
        """Robot thread: the halt path (a no-op when already halted), then the actuators
        stopped where they are."""
        b = self._backend
        if b is None:
            return
        b.task.halt(STOP_REASON, source="console")
        b.task.halt_switch.stop_devices()
        self._note_latency()

    def _run_order(self) -> None:
        b = self._backend
        assert b is not None
        while True:
            with self._lock:
                if not self.pending or self._stop.is_set():
                    break
                item = self.pending.pop(0)
                self.current_item = item
            res = b.task.run_item(item)
            delivered = bool(b.world.delivered(item)) if b.world is not None else None
            ann = annotate_attempt(res)
            with self._lock:
                if ann is not None:
                    self._near = (encode_jpeg(ann), time.time())
                self.results.append(
                    {
                        "item": item,
                        "outcome": res.outcome.value,
                        "reason": res.reason,
                        "delivered": delivered,
                        "states": list(res.states),
                        "grasp": None if res.grasp is None else res.grasp.strategy,
                    }
                )
            if res.outcome.halts or self._stop.is_set():
                break
        if self._stop.is_set():
            self._halt_now()
        self._publish_items()
        self._publish_live(None)
        with self._lock:
            self.current_item = None
            self.pending = []
            if self._stop.is_set():
                self.status = "stopped"
            elif b.task.halted is not None:
                self.status = "halted"
            else:
                self.status = "idle"

    def _publish_items(self) -> None:
        b = self._backend
        self._last_items = time.perf_counter()
        if b is None:
            return
        rows = []
        for name in b.items:
            row: dict[str, Any] = {"name": name, "on_shelf": None, "delivered": None}
            if b.world is not None:
                row["on_shelf"] = bool(b.world.item_on_shelf(name))
                row["delivered"] = bool(b.world.delivered(name))
            rows.append(row)
        with self._lock:
            self._items = rows

    def _publish_frame(self, frame: Any) -> bytes:
        """Annotate a left/right frame (ground-truth masks in simulation) and publish it."""
        b = self._backend
        masks: dict[str, np.ndarray] = {}
        gt = getattr(frame, "ground_truth", None)
        if gt is not None and b is not None:
            for name in b.items:
                ids = [k for k, v in gt.names.items() if v == name]
                m = np.isin(gt.instance_ids, ids)
                if m.sum() >= 50:
                    masks[name] = m
        jpeg = encode_jpeg(annotate_masks(frame.rgb, masks))
        with self._lock:
            self._live = (jpeg, time.time())
        return jpeg

    def _publish_live(self, fut: Future[bytes] | None) -> None:
        b = self._backend
        try:
            if b is None:
                raise LightgraspError("no world")
            jpeg = self._publish_frame(b.camera.capture("left"))
        except Exception as exc:
            with self._lock:
                if fut is not None and self._render_wanted is fut:
                    self._render_wanted = None
            if fut is not None and not fut.done():
                fut.set_exception(exc)
            return
        with self._lock:
            if self._render_wanted is not None:
                # every waiting request is answered by this frame
                waiting, self._render_wanted = self._render_wanted, None
                if not waiting.done():
                    waiting.set_result(jpeg)
        if fut is not None and not fut.done():
            fut.set_result(jpeg)
