"""MiR100 through its REST API v2.0.0 (``http://HOST/api/v2.0.0/``, httpx).

Headers: ``Authorization: Basic base64(user + ":" + sha256_hex(password))``,
``Accept-Language: en_US``, ``Content-Type: application/json``. Used here:

- ``GET status``: ``position {x, y, orientation}`` (metres, degrees) in the MiR map
  frame, which is the task's world frame, so the pose is our ``BasePose(x, y, yaw)``;
  ``state_id`` (3 Ready, 4 Pause, 10 EmergencyStop, 12 Error), ``battery_percentage``,
  ``errors``.
- ``POST mission_queue {"mission_id", "priority", "parameters": [{"id", "value"}]}``:
  moves run one configured mission (a "Move to coordinate" action whose X, Y and
  Orientation are mission variables; GUID and variable ids in the hardware YAML).
- ``GET mission_queue/{id}``: polled until ``state`` is "Done" (or "Aborted" /
  "Failed"), with the status checked on every poll for an emergency stop or an error.
- ``PUT status {"state_id": 4}`` (pause) and ``DELETE mission_queue`` to stop: on
  every halt, critical error and lost connection, retried ``STOP_RETRIES`` times
  (a MiR that cannot be reached keeps driving its mission otherwise).
- ``GET mission_queue``: before a move, a mission of someone else's still Pending or
  Executing refuses it ("queue_busy"); while ours runs, the robot's state is watched
  on every poll: paused ("paused", at once, not at the timeout), error, e-stop.

Reads raise :class:`HardwareError` (:class:`MiRConnectionError` when the robot cannot
be reached); ``move_to`` reports failures as ``MotionResult(False, reason)`` with reason
"connection_lost", "emergency_stop", "base_error", "paused", "mission_aborted",
"timeout" or "goal_not_reached". httpx is imported when a client is made.
"""

from __future__ import annotations

import base64
import hashlib
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from lightgrasp.config.hardware import MiRConfig
from lightgrasp.hardware.protocols import BasePose, HardwareError, MotionResult

STATE_READY, STATE_PAUSE, STATE_ESTOP, STATE_ERROR = 3, 4, 10, 12
_FAILED = ("Aborted", "Failed", "Cancelled", "Error")
_ACTIVE = ("Pending", "Executing")
STOP_RETRIES = 5


class MiRConnectionError(HardwareError):
    """The MiR did not answer (refused, timed out, dropped the connection)."""


def auth_header(user: str, password: str) -> str:
    """``Basic base64(user:sha256_hex(password))`` as the MiR expects."""
    digest = hashlib.sha256(password.encode("utf-8")).hexdigest()
    return "Basic " + base64.b64encode(f"{user}:{digest}".encode()).decode("ascii")


def mission_payload(
    goal: BasePose, cfg: MiRConfig, *, max_speed_m_s: float | None = None
) -> dict[str, Any]:
    """The ``POST mission_queue`` body that drives to ``goal`` (world = MiR map frame).

    ``max_speed_m_s`` (the robot config's ``speeds.base_m_s``) goes out as the mission
    variable ``parameters.speed``: the move mission's "Set planner settings" action
    (maximum speed) must use it. The MiR's acceleration and turn rate are its own
    settings: the config's base acceleration / yaw rate drive the simulation only."""
    m = cfg.move_mission
    yaw = math.degrees(goal.yaw) if cfg.orientation_units == "deg" else goal.yaw
    params = [
        {"id": m.param_x, "value": round(float(goal.x), 4)},
        {"id": m.param_y, "value": round(float(goal.y), 4)},
        {"id": m.param_yaw, "value": round(float(yaw), 3)},
    ]
    if max_speed_m_s is not None:
        params.append({"id": m.param_speed, "value": round(float(max_speed_m_s), 3)})
    return {"mission_id": m.guid, "priority": m.priority, "parameters": params}


@dataclass(frozen=True)
class MiRStatus:
    pose: BasePose
    state_id: int
    state_text: str
    battery_percentage: float
    errors: tuple[str, ...]

    @property
    def emergency_stopped(self) -> bool:
        return self.state_id == STATE_ESTOP


def parse_status(data: Any, orientation_units: str = "deg") -> MiRStatus:
    """``GET status`` JSON -> :class:`MiRStatus` (HardwareError on missing fields)."""
    try:
        pos = data["position"]
        yaw = float(pos["orientation"])
        if orientation_units == "deg":
            yaw = math.radians(yaw)
        pose = BasePose(float(pos["x"]), float(pos["y"]), math.remainder(yaw, 2 * math.pi))
        errors = tuple(
            str(e.get("description", e)) if isinstance(e, dict) else str(e)
            for e in data.get("errors") or []
        )
        st = MiRStatus(
            pose=pose,
            state_id=int(data["state_id"]),
            state_text=str(data.get("state_text", "")),
            battery_percentage=float(data.get("battery_percentage", float("nan"))),
            errors=errors,
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise HardwareError(f"mir: malformed status reply ({exc!r})") from None
    if not all(math.isfinite(v) for v in (pose.x, pose.y, pose.yaw)):
        raise HardwareError(f"mir: non-finite position in the status reply: {pos}")
    return st


class MiRClient:
    """Thin typed wrapper of the REST calls (one ``httpx.Client``, keep-alive)."""

    def __init__(self, cfg: MiRConfig, *, transport: Any = None) -> None:
        try:
            import httpx
        except ImportError as exc:
            raise HardwareError(
                f"mir: httpx is not installed ({exc}); install the 'robot' extra"
            ) from None

        password = cfg.resolve_password()
        if password is None:
            hint = f"set ${cfg.password_env}" if cfg.password_env else "set base.password"
            raise HardwareError(f"mir: no password configured ({hint})")
        self.cfg = cfg
        self._httpx = httpx
        self._client = httpx.Client(
            base_url=cfg.base_url,
            headers={
                "Authorization": auth_header(cfg.user, password),
                "Accept-Language": "en_US",
                "Content-Type": "application/json",
            },
            timeout=cfg.timeout_s,
            transport=transport,
        )

    def request(self, method: str, path: str, body: Any = None) -> Any:
        """JSON of a 2xx reply (None when empty); HardwareError otherwise."""
        hx = self._httpx
        what = f"{method} {path}"
        try:
            r = self._client.request(method, path, json=body)
        except hx.TimeoutException:
            raise MiRConnectionError(
                f"mir: {what}: no reply within {self.cfg.timeout_s:g} s"
            ) from None
        except hx.TransportError as exc:
            raise MiRConnectionError(f"mir: {what}: connection failed: {exc}") from None
        if r.status_code == 401:
            raise HardwareError(f"mir: {what}: 401 Unauthorized (check user and password)")
        if r.status_code >= 400:
            raise HardwareError(f"mir: {what}: HTTP {r.status_code}: {r.text[:120]!r}")
        if not r.content:
            return None
        try:
            return r.json()
        except ValueError:
            snippet = r.text[:60]
            raise HardwareError(f"mir: {what}: malformed reply (not JSON): {snippet!r}") from None

    def status(self) -> MiRStatus:
        return parse_status(self.request("GET", "status"), self.cfg.orientation_units)

    def set_state(self, state_id: int) -> None:
        self.request("PUT", "status", {"state_id": int(state_id)})

    def missions(self) -> list[dict[str, Any]]:
        data = self.request("GET", "missions")
        if not isinstance(data, list):
            raise HardwareError("mir: malformed reply to GET missions (not a list)")
        return data

    def queue_mission(self, payload: dict[str, Any]) -> int:
        data = self.request("POST", "mission_queue", payload)
        try:
            return int(data["id"])
        except (KeyError, TypeError, ValueError):
            raise HardwareError(f"mir: malformed reply to POST mission_queue: {data!r}") from None

    def mission_state(self, queue_id: int) -> str:
        data = self.request("GET", f"mission_queue/{int(queue_id)}")
        if not isinstance(data, dict) or not isinstance(data.get("state"), str):
            raise HardwareError(f"mir: malformed mission_queue/{queue_id} reply: {data!r}")
        return data["state"]

    def clear_queue(self) -> None:
        self.request("DELETE", "mission_queue")

    def queue(self) -> list[dict[str, Any]]:
        data = self.request("GET", "mission_queue")
        if not isinstance(data, list):
            raise HardwareError("mir: malformed reply to GET mission_queue (not a list)")
        return [e for e in data if isinstance(e, dict)]

    def close(self) -> None:
        self._client.close()


class MiRBase:
    """``MobileBase`` protocol on a MiR100 (see the module docstring)."""

    def __init__(
        self,
        client: MiRClient,
        *,
        echo: Callable[[str], None] | None = None,
        sleep: Callable[[float], None] = time.sleep,
        max_speed_m_s: float | None = None,
    ) -> None:
        self.client = client
        self.cfg = client.cfg
        self.echo = echo
        self.max_speed_m_s = max_speed_m_s
        self._sleep = sleep

    @classmethod
    def connect(cls, cfg: MiRConfig, **kw: Any) -> MiRBase:
        return cls(MiRClient(cfg), **kw)

    def status(self) -> MiRStatus:
        return self.client.status()

    def pose(self) -> BasePose:
        return self.client.status().pose

    def battery(self) -> float:
        return self.client.status().battery_percentage

    def errors(self) -> tuple[str, ...]:
        return self.client.status().errors

    def is_emergency_stopped(self) -> bool:
        return self.client.status().emergency_stopped

    def pause(self) -> None:
        self.client.set_state(STATE_PAUSE)

    def resume(self) -> None:
        self.client.set_state(STATE_READY)

    def stop(self) -> bool:
        """Pause the robot and clear the mission queue, each retried up to
        ``STOP_RETRIES`` times (``poll_s`` apart); True when both went through."""
        done = {"pause": False, "clear": False}
        for attempt in range(STOP_RETRIES):
            for name, call in (("pause", self.pause), ("clear", self.client.clear_queue)):
                if done[name]:
                    continue
                try:
                    call()
                    done[name] = True
                except HardwareError:
                    pass
            if all(done.values()):
                return True
            self._sleep(min(self.cfg.poll_s, 0.2) * (attempt + 1))
        return False

    def move_to(self, goal: BasePose) -> MotionResult:
        vals = (goal.x, goal.y, goal.yaw)
        if not all(math.isfinite(v) for v in vals):
            return MotionResult(False, "bad_goal")
        t0 = time.monotonic()
        try:
            return self._move(goal, t0)
        except MiRConnectionError:
            self.stop()  # a mission may still be driving: pause it as soon as it answers
            return MotionResult(False, "connection_lost", time.monotonic() - t0)
        except HardwareError:
            self.stop()
            return MotionResult(False, "base_error", time.monotonic() - t0)

    def _blocked(self, st: MiRStatus) -> str | None:
        if st.state_id == STATE_ESTOP:
            return "emergency_stop"
        if st.state_id == STATE_ERROR:
            return "base_error"
        if st.state_id == STATE_PAUSE:
            return "paused"
        return None

    def _move(self, goal: BasePose, t0: float) -> MotionResult:
        why = self._blocked(self.client.status())
        if why is not None:
            return MotionResult(False, why, 0.0)
        if any(e.get("state") in _ACTIVE for e in self.client.queue()):
            return MotionResult(False, "queue_busy", 0.0)  # another mission would run first
        payload = mission_payload(goal, self.cfg, max_speed_m_s=self.max_speed_m_s)
        if self.echo is not None:
            self.echo(f"POST mission_queue {payload}")
        qid = self.client.queue_mission(payload)
        deadline = t0 + self.cfg.move_timeout_s
        while True:
            state = self.client.mission_state(qid)
            if state == "Done":
                break
            why = self._blocked(self.client.status())
            if state in _FAILED:
                reason = why if why in ("emergency_stop", "base_error") else "mission_aborted"
                return MotionResult(False, reason, time.monotonic() - t0)
            if why is not None:  # paused (stays paused), error, e-stop: noticed at once
                self.stop()
                return MotionResult(False, why, time.monotonic() - t0)
            if time.monotonic() > deadline:
                self.stop()
                return MotionResult(False, "timeout", time.monotonic() - t0)
            self._sleep(self.cfg.poll_s)
        p = self.client.status().pose
        dist = math.hypot(p.x - goal.x, p.y - goal.y)
        dyaw = abs(math.remainder(p.yaw - goal.yaw, 2 * math.pi))
        if dist > self.cfg.goal_tolerance_m or dyaw > self.cfg.goal_tolerance_rad:
            return MotionResult(False, "goal_not_reached", time.monotonic() - t0)
        return MotionResult(True, "", time.monotonic() - t0)

    def close(self) -> None:
        self.client.close()


def probe(cfg: MiRConfig) -> dict[str, object]:
    """Read-only check for ``hw check``: GET status and GET missions."""
    client = MiRClient(cfg)
    try:
        st = client.status()
        guids = {str(m.get("guid")) for m in client.missions() if isinstance(m, dict)}
    finally:
        client.close()
    return {
        "state": f"{st.state_id} {st.state_text}",
        "battery_%": round(st.battery_percentage, 1),
        "pose": [round(st.pose.x, 3), round(st.pose.y, 3), round(math.degrees(st.pose.yaw), 1)],
        "errors": list(st.errors),
        "move_mission": "found" if cfg.move_mission.guid in guids else "MISSING",
    }
