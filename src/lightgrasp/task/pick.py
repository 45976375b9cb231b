"""The mobile pick-and-place task as an explicit state machine (paper sections 2.3-2.5).

One call of :meth:`PickAndPlace.run_item` is one attempt: detect from the start pose
(~1.5 m), align the base to the designed distance, detect again, plan a width-aware
grasp, approach, grasp, lift, carry to the table, place in the next free slot and
return. Every state change, detection and motion command is logged; every arm command
passes the :class:`~lightgrasp.task.gate.GatedArm`.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, TypeVar

import numpy as np

from lightgrasp.config.robot import RobotConfig
from lightgrasp.config.task import TaskConfig
from lightgrasp.errors import DepthError, InputError, NoGraspError, PerceptionError
from lightgrasp.geometry import (
    invert,
    make_transform,
    matrix_to_pose,
    rot_z,
    transform_points,
)
from lightgrasp.hardware.protocols import (
    BasePose,
    Camera,
    CameraUnavailableError,
    Frame,
    Gripper,
    HardwareError,
    MobileBase,
)
from lightgrasp.kinematics import (
    ArmModel,
    NoSolutionError,
    OutOfEnvelopeError,
    check_envelope,
    inverse,
    mobile2arm_base,
    mobile2world,
)
from lightgrasp.perception import (
    Grasp,
    ObjectPoints,
    ObjectPose2D,
    estimate_pose,
    object_points,
)
from lightgrasp.perception.grasp_options import GraspOptions, plan_grasp_options
from lightgrasp.task.events import EventLog
from lightgrasp.task.gate import GatedArm
from lightgrasp.task.grasp_choice import choose_grasp
from lightgrasp.task.outcomes import Outcome, State, TaskFault, UnsafeCommandError
from lightgrasp.task.perceivers import ItemNotFoundError, ItemObservation, Perceiver
from lightgrasp.task.poses import (
    midway,
    upright_tool_rotation,
    wrist_camera_box,
    wrist_turn_to,
)
from lightgrasp.task.site import Site

T = TypeVar("T")


@dataclass
class Detection:
    """One detection: the frame, what was seen and where (arm base and world)."""

    frame: Frame
    observation: ItemObservation
    cam2base: np.ndarray
    P_base: np.ndarray  # item centre (median of its 3D points), arm base frame
    P_world: np.ndarray
    time_s: float  # frame in hand -> observation + 3D position
    pose2d: ObjectPose2D | None = None  # the mask's PCA pose
    points: ObjectPoints | None = None  # its 3-D points (the grasp planner reuses them)


@dataclass
class AttemptResult:
    """What the task believes happened (the benchmark checks the world separately)."""

    item: str
    outcome: Outcome
    reason: str = ""
    exec_time_s: float | None = None  # image captured -> grasp pose generated
    perception_times_s: list[float] = field(default_factory=list)
    grasp: Grasp | None = None
    camera_side: str = ""
    near: Detection | None = None
    last_frame: Frame | None = None  # the attempt's last captured frame (any view)
    last_cam2base: np.ndarray | None = None  # its camera pose when it was captured
    states: list[str] = field(default_factory=list)
    extra: dict[str, Any] = field(default_factory=dict)


class ValueRangeError(InputError):
    """A computed value (depth, grasp point, joint solution) outside its permissible range."""


class PickAndPlace:
    """Drives an arm, gripper, mobile base and camera through one pick per call."""

    def __init__(
        self,
        *,
        arm: GatedArm,
        gripper: Gripper,
        base: MobileBase,
        camera: Camera,
        perceiver: Perceiver,
        robot_cfg: RobotConfig,
        arm_model: ArmModel,
        task_cfg: TaskConfig,
        site: Site,
        log: EventLog,
        item_masses_kg: Mapping[str, float] | None = None,
    ) -> None:
        self.arm = arm
        self.gripper = gripper
        self.base = base
        self.camera = camera
        self.perceiver = perceiver
        self.robot = robot_cfg
        self.model = arm_model
        self.cfg = task_cfg
        self.site = site
        self.log = log
        self.item_masses_kg = dict(item_masses_kg or {})
        self.next_slot = 0
        self.halted: Outcome | None = None
        self._mobile2arm = mobile2arm_base(robot_cfg)
        self._camera_box = wrist_camera_box(robot_cfg)

    # ------------------------------------------------------------------ helpers
    def _enter(self, result: AttemptResult, state: State, **fields: Any) -> None:
        result.states.append(state.value)
        self.log.add("state", state=state.value, item=result.item, **fields)

    def grip_force(self, item: str) -> float:
        """Squeeze force (N) for ``item``: ``motion.grip_force_n``, more for heavy items
        (``grip_force_per_kg_n`` x its mass when known), within the gripper's range."""
        m = self.cfg.motion
        force = max(m.grip_force_n, m.grip_force_per_kg_n * self.item_masses_kg.get(item, 0.0))
        lo, hi = self.robot.gripper.force_n
        return float(min(max(force, lo), hi))

    def _arm2world(self) -> np.ndarray:
        return mobile2world(self.base.pose()) @ self._mobile2arm

    def _capture(self, result: AttemptResult) -> Frame:
        """Left sensor first, then the right one; neither -> camera_fault (halt)."""
        primary = self.cfg.perception.camera_side
        sides = [primary, "right" if primary == "left" else "left"]
        for side in sides:
            if not self.camera.available(side):  # type: ignore[arg-type]
                self.log.add("camera", side=side, available=False)
                continue
            try:
                frame = self.camera.capture(side)  # type: ignore[arg-type]
            except CameraUnavailableError as exc:
                self.log.add("camera", side=side, available=False, error=str(exc))
                continue
            if side != primary:
                self.log.add("fallback", what="camera", used=side)
            result.camera_side = side
            result.last_frame = frame
            result.last_cam2base = self.arm.flange_pose() @ frame.cam2flange
            return frame
        raise TaskFault(Outcome.CAMERA_FAULT, "no camera sensor available: maintenance required")

    def _detect(self, result: AttemptResult, item: str, *, coarse: bool = False) -> Detection:
        """One detection; ``coarse`` (the far view) uses ``far_detector_confidence``."""
        frame = self._capture(result)
        t0 = time.perf_counter()
        p = self.cfg.perception
        threshold = p.far_detector_confidence if coarse else p.detector_confidence
        obs = self.perceiver.observe(
            frame, item, min_confidence=threshold if threshold != p.detector_confidence else None
        )
        if obs.confidence < threshold:
            raise ItemNotFoundError(
                f"{item} detected with confidence {obs.confidence:.2f} < {threshold:.2f}"
            )
        cam2base = result.last_cam2base  # the camera pose read when the frame came in
        assert cam2base is not None
        lo, hi = self.robot.camera.depth_range_m
        pose2d = estimate_pose(obs.mask)
        pts = object_points(
            pose2d, frame.depth, frame.intrinsics, cam2base, min_depth=lo, max_depth=hi
        )
        if len(pts) < 20:
            raise DepthError(f"{item}: only {len(pts)} valid depth pixels in its mask")
        P_base = np.median(pts.P_base, axis=0)
        P_world = transform_points(self._arm2world(), P_base)
        dt = time.perf_counter() - t0
        self.log.add(
            "detection",
            item=item,
            side=frame.side,
            pixels=int(obs.mask.sum()),
            confidence=obs.confidence,
            P_base=P_base,
            P_world=P_world,
            time_s=dt,
        )
        return Detection(frame, obs, cam2base, P_base, P_world, dt, pose2d, pts)

    def _move_j(self, q: np.ndarray) -> None:
        s = self.robot.speeds
        self._check_motion(self.arm.move_j(q, speed=s.joint_rad_s, acceleration=s.joint_acc_rad_s2))

    def _move_l_tcp(self, tcp2base: np.ndarray) -> None:
        s = self.robot.speeds
        self._check_motion(
            self.arm.move_l_tcp(tcp2base, speed=s.linear_m_s, acceleration=s.linear_acc_m_s2)
        )

    def _check_motion(self, res: Any) -> None:
        if res.completed:
            return
        if res.reason in ("contact", "protective_stop", "emergency_stop"):
            raise TaskFault(Outcome.EMERGENCY_STOP, f"arm stopped: {res.reason}")
        if res.reason == "no_ik":
            raise TaskFault(Outcome.UNREACHABLE, "no possible solutions along the path")
        raise TaskFault(Outcome.CRITICAL_ERROR, f"motion did not complete: {res.reason}")

    def _ik(self, tcp2base: np.ndarray, q_near: np.ndarray) -> np.ndarray:
        flange2base = tcp2base @ invert(self.arm_tcp_offset)
        q_near = np.asarray(q_near, dtype=float)
        if q_near.shape != (6,) or not np.all(np.isfinite(q_near)):
            raise ValueRangeError(f"joint readings out of range: {q_near!r}")
        try:
            q = inverse(flange2base, q_near, self.model)
        except NoSolutionError as exc:
            raise TaskFault(Outcome.UNREACHABLE, f"no possible solutions: {exc}") from exc
        jump = float(np.max(np.abs(q - q_near)))
        if jump > self.robot.arm.max_joint_jump:
            raise ValueRangeError(
                f"joint solution {np.degrees(jump):.0f} deg away from q_near "
                f"(limit {np.degrees(self.robot.arm.max_joint_jump):.0f} deg)"
            )
        return q

    @property
    def arm_tcp_offset(self) -> np.ndarray:
        from lightgrasp.kinematics import flange2tcp

        return flange2tcp(self.robot)

    def _base_goal_for(self, P_world: np.ndarray, yaw: float, dx: float, dy: float) -> BasePose:
        """Base pose with heading ``yaw`` that puts ``P_world`` at (dx, dy) in the arm frame."""
        offset = transform_points(self._mobile2arm, np.array([dx, dy, 0.0]))
        c, s = np.cos(yaw), np.sin(yaw)
        bx = P_world[0] - (c * offset[0] - s * offset[1])
        by = P_world[1] - (s * offset[0] + c * offset[1])
        return BasePose(float(bx), float(by), float(yaw))

    def _move_base(self, goal: BasePose) -> None:
        if self.arm.halted is not None:
            raise TaskFault(Outcome.CRITICAL_ERROR, "halted: the base may not move")
        self.log.add("base", command="move_to", goal=[goal.x, goal.y, goal.yaw])
        res = self.base.move_to(goal)
        if not res.completed:
            raise TaskFault(Outcome.EMERGENCY_STOP, f"base stopped: {res.reason}")

    def near_view_tcp(self, P_base: np.ndarray) -> np.ndarray:
        """TCP pose that puts the left camera on the line of sight to ``P_base``."""
        R_tool = upright_tool_rotation(np.array([1.0, 0.0, 0.0]))
        from lightgrasp.kinematics import tool2camera

        tool2cam = tool2camera(self.robot, "left")
        optical = R_tool @ tool2cam[:3, :3] @ np.array([0.0, 0.0, 1.0])
        cam_pos = P_base - self.cfg.alignment.near_view_distance_m * optical
        flange_pos = cam_pos - R_tool @ tool2cam[:3, 3]
        flange2base = make_transform(R_tool, flange_pos)
        return flange2base @ self.arm_tcp_offset

    # ---------------------------------------------------------------- the attempt
    def run_item(self, item: str) -> AttemptResult:
        result = AttemptResult(item=item, outcome=Outcome.DELIVERED)
        if self.halted is not None:
            result.outcome = self.halted
            result.reason = "robot halted earlier in this run: no further motion"
            return result
        try:
            self._run(item, result)
        except TaskFault as fault:
            result.outcome, result.reason = fault.outcome, fault.reason
        except (DepthError, InputError) as exc:
            result.outcome, result.reason = Outcome.CRITICAL_ERROR, f"value out of range: {exc}"
        except UnsafeCommandError as exc:
            result.outcome, result.reason = Outcome.UNREACHABLE, f"no possible solutions: {exc}"
        except HardwareError as exc:  # a device stopped answering or reported a fault
            result.outcome, result.reason = Outcome.CRITICAL_ERROR, f"hardware fault: {exc}"
        self.log.add("outcome", item=item, outcome=result.outcome.value, reason=result.reason)
        if result.outcome.halts:
            self.halted = result.outcome
            if self.arm.halted is None:
                self.arm.halt(result.outcome.value)
            self._enter(result, State.FAULT, outcome=result.outcome.value)
        elif result.outcome is not Outcome.DELIVERED:
            self._recover(result)
        return result

    def _recover(self, result: AttemptResult) -> None:
        """After a non-halting failure: let go, back off, go back to the start pose."""
        try:
            self.gripper.open()
            self._enter(result, State.RETURN, recovering=True)
            tcp = self.arm.tcp_pose()
            up = tcp.copy()
            up[2, 3] = min(up[2, 3] + 0.05, self.robot.envelope.z[1])
            back = up.copy()
            back[:3, 3] -= 0.10 * tcp[:3, 2] * np.array([1.0, 1.0, 0.0])
            for target in (up, back):
                try:
                    check_envelope(target[:3, 3], self.robot.envelope)
                except OutOfEnvelopeError:
                    continue
                self._move_l_tcp(target)
            self._move_j(self.site.observe_q_array)
            self._move_base(self.site.start)
        except (TaskFault, UnsafeCommandError) as exc:
            self.log.add("recover_failed", reason=str(exc))

    def _run(self, item: str, result: AttemptResult) -> None:
        a, m = self.cfg.alignment, self.cfg.motion
        # -- detect far, from the start pose ---------------------------------------
        self._enter(result, State.DETECT_FAR)
        far = self._retry_values(
            result, "far detection", lambda: self._detect_with_retries(result, item, near=False)
        )
        result.perception_times_s.append(far.time_s)
        # -- align the base to the designed distance ----------------------------------
        self._enter(result, State.ALIGN_BASE)
        goal = self._base_goal_for(far.P_world, self.site.shelf_yaw, a.designed_x_m, a.designed_y_m)
        # Where the item will be in the arm frame once the base is there: put the arm in
        # the near-view pose first (in free space), then drive up to the shelf.
        P_expected = np.array([a.designed_x_m, a.designed_y_m, far.P_base[2]])
        self._move_j(self._ik(self.near_view_tcp(P_expected), self.arm.joint_positions()))
        self._move_base(goal)
        # -- detect near and plan the grasp ------------------------------------------
        near, grasp, q_pre = self._retry_values(
            result,
            "near detection and grasp planning",
            lambda: self._perceive_and_plan(result, item),
        )
        # -- approach and grasp -------------------------------------------------------
        self._enter(result, State.APPROACH)
        self.gripper.open(width_mm=grasp.opening_width_m * 1000.0)
        self._move_j(q_pre)
        self._move_l_tcp(grasp.tcp2base)
        self._enter(result, State.GRASP)
        force = self.grip_force(item)
        grip = self.gripper.close(force_n=force)
        self.log.add(
            "gripper",
            command="close",
            force_n=force,
            object_detected=grip.object_detected,
            width_mm=grip.width_mm,
        )
        if not grip.object_detected:
            raise TaskFault(Outcome.GRASP_FAILED, "gripper closed without an object")
        # -- lift and retreat ---------------------------------------------------------------
        self._enter(result, State.LIFT)
        lift = grasp.tcp2base.copy()
        lift[2, 3] += m.lift_height_m
        self._move_l_tcp(lift)
        retreat = lift.copy()
        retreat[:3, 3] -= m.pregrasp_distance_m * grasp.approach
        if grasp.approach[2] < -0.5:  # from above: the retreat is straight up
            retreat = lift.copy()
            retreat[2, 3] += m.pregrasp_distance_m
        self._move_l_tcp(retreat)
        # Carry pose: pulled in towards the base and high enough that the item's bottom
        # clears the table top by carry_clearance when the base arrives there.
        h_grasp = float(self._tcp_world(grasp.tcp2base)[2] - self.site.board_top_z)
        table_in_arm = self.site.table_top_z - float(self._arm2world()[2, 3])
        carry = retreat.copy()
        carry[0, 3] = max(self.robot.envelope.x[0] + 0.05, carry[0, 3] - 0.05)
        carry[2, 3] = min(
            max(carry[2, 3], table_in_arm + h_grasp + m.carry_clearance_m),
            self.robot.envelope.z[1],
        )
        self._move_l_tcp(carry)
        self._require_object("lift")
        # -- carry to the table -----------------------------------------------------------
        self._enter(result, State.CARRY)
        slot = self.site.delivery_slots[self.next_slot % len(self.site.delivery_slots)]
        P_slot = np.array([slot[0], slot[1], self.site.table_top_z])
        place_goal = self._base_goal_for(P_slot, self.site.table_yaw, a.place_x_m, 0.0)
        # Back straight out from the shelf before turning (the held item must not sweep
        # into the shelf), then on to the table; the grasp is checked after every leg
        # (fallback 6: stop on a lost grasp, do not place).
        here = self.base.pose()
        back_out = self._backed_out(here)
        for leg in (back_out, midway(back_out, place_goal), place_goal):
            self._move_base(leg)
            self._require_object("carry")
        # -- place --------------------------------------------------------------------------
        self._enter(result, State.PLACE, slot=self.next_slot)
        P_slot_base = transform_points(invert(self._arm2world()), P_slot)
        place = carry.copy()
        if grasp.approach[2] < -0.5:
            # Held from above: roll the wrist (joint 6 only, a turn about the vertical) so
            # tool y points back at the robot: the wrist camera (tool +y) stays off the
            # items already placed beside this slot, and an item held across its long
            # axis (a lying bottle) lies across the row of slots, not into its neighbours.
            turn = wrist_turn_to(place[:3, :3], np.array([-1.0, 0.0, 0.0]))
            if abs(turn) > 1e-6:
                # joint 6 turns about the flange z, which points down here: +d on the
                # joint is a turn of -d about the vertical
                q = self.arm.joint_positions().copy()
                q[5] = self._wrap_into_limits(q[5] - turn, 5)
                self._move_j(q)
                place[:3, :3] = rot_z(turn) @ place[:3, :3]
        place[:3, 3] = P_slot_base + np.array([0.0, 0.0, h_grasp + m.place_clearance_m])
        above = place.copy()
        above[2, 3] += m.pregrasp_distance_m * 0.6
        self._move_l_tcp(above)
        self._move_l_tcp(place)
        # Release fully open: an item that turned in the fingers (or a ring held by its
        # wall, one finger through the hole) must not stay on a finger as the arm backs
        # off. The slots are far enough apart for the full stroke.
        self.gripper.open()
        self.next_slot += 1
        # -- return ---------------------------------------------------------------------------
        self._enter(result, State.RETURN)
        back = place.copy()
        if grasp.approach[2] < -0.5:
            back[2, 3] += m.pregrasp_distance_m
        else:
            back[:3, 3] -= m.pregrasp_distance_m * grasp.approach
            # straight back: a rise here would lift a handle or lip over a finger
        self._move_l_tcp(back)
        # straight up above the placed items before the joint-space move swings the arm
        clear = back.copy()
        clear[2, 3] = min(
            max(back[2, 3], table_in_arm + m.return_clearance_m), self.robot.envelope.z[1]
        )
        if clear[2, 3] > back[2, 3] + 1e-3:
            self._move_l_tcp(clear)
        self._move_j(self.site.observe_q_array)
        self._move_base(self.site.start)
        self._enter(result, State.DONE)

    def _wrap_into_limits(self, value: float, joint: int) -> float:
        lo, hi = self.model.joint_limits[joint]
        for k in (0.0, -2 * np.pi, 2 * np.pi):
            if lo <= value + k <= hi:
                return float(value + k)
        return float(value)

    def _backed_out(self, here: BasePose) -> BasePose:
        """The base pose straight back from ``here`` to the start pose's distance."""
        start = self.site.start
        c, s = np.cos(here.yaw), np.sin(here.yaw)
        # distance along the heading from the start pose to here
        ahead = (here.x - start.x) * c + (here.y - start.y) * s
        if ahead <= 0.0:
            return here
        return BasePose(here.x - ahead * c, here.y - ahead * s, here.yaw)

    def _tcp_world(self, tcp2base: np.ndarray) -> np.ndarray:
        return transform_points(self._arm2world(), tcp2base[:3, 3])

    def _require_object(self, when: str) -> None:
        if not self.gripper.object_detected():
            raise TaskFault(Outcome.GRASP_FAILED, f"grasp lost during {when}")

    def _plan(self, near: Detection) -> GraspOptions:
        f, obs = near.frame, near.observation
        try:
            return plan_grasp_options(
                obs.mask,
                f.depth,
                f.intrinsics,
                near.cam2base,
                gripper=self.robot.gripper,
                obstacles=obs.obstacles,
                approach_upright=(1.0, 0.0, 0.0),
                pregrasp_distance=self.cfg.motion.pregrasp_distance_m,
                min_depth=self.robot.camera.depth_range_m[0],
                max_depth=self.robot.camera.depth_range_m[1],
                camera_box=self._camera_box,
                pose2d=near.pose2d,
                points=near.points,
            )
        except NoGraspError as exc:
            raise TaskFault(Outcome.UNREACHABLE, f"no feasible grasp: {exc.reason}") from exc

    def _perceive_and_plan(
        self, result: AttemptResult, item: str
    ) -> tuple[Detection, Grasp, np.ndarray]:
        """Detect near, plan the grasp, check it against the envelope and the IK."""
        self._enter(result, State.DETECT_NEAR)
        near = self._detect_with_retries(result, item, near=True)
        result.near = near
        self._enter(result, State.PLAN_GRASP)
        t0 = time.perf_counter()
        options = self._plan(near)
        result.exec_time_s = (time.perf_counter() - t0) + near.time_s
        result.perception_times_s.append(result.exec_time_s)
        result.grasp = options.first[0]
        self._check_grasp_values(near, result.grasp)  # the same point for every option
        # q-near over the grasps and their half-turn twins; unreachable, not a halt
        choice = choose_grasp(
            options,
            self._joint_readings(),
            model=self.model,
            flange2tcp=self.arm_tcp_offset,
            envelope=self.robot.envelope,
            max_joint_jump=self.robot.arm.max_joint_jump,
        )
        grasp = result.grasp = choice.grasp
        self.log.add(
            "grasp",
            item=item,
            strategy=grasp.strategy,
            posture=grasp.posture,
            command=grasp.command,
            width_m=grasp.object_width_m,
            opening_m=grasp.opening_width_m,
            exec_time_s=result.exec_time_s,
            half_turn=choice.twin,
            option=choice.group,
            joint_jump_deg=float(np.degrees(choice.jump_rad)),
            tried=list(choice.tried),
        )
        return near, grasp, choice.q_pre

    def _joint_readings(self) -> np.ndarray:
        """The current joints; readings that are not six finite numbers are a value out
        of range (a sensor fault), unlike a grasp the arm cannot reach."""
        q = np.asarray(self.arm.joint_positions(), dtype=float)
        if q.shape != (6,) or not np.all(np.isfinite(q)):
            raise ValueRangeError(f"joint readings out of range: {q!r}")
        return q

    def _check_grasp_values(self, near: Detection, grasp: Grasp) -> None:
        """Fallback 4's range checks on the grasp point (camera frame and base frame)."""
        P = np.asarray(grasp.P_grasp_base, float)
        if not np.all(np.isfinite(P)) or not np.all(np.isfinite(grasp.tcp2base)):
            raise ValueRangeError("grasp point is not finite")
        P_cam = transform_points(invert(near.cam2base), P)
        lo, hi = self.robot.camera.depth_range_m
        if not lo <= P_cam[2] <= hi:
            raise ValueRangeError(
                f"grasp point {P_cam[2]:.3f} m from the camera, outside its range {lo}-{hi} m"
            )

    def _retry_values(self, result: AttemptResult, what: str, step: Callable[[], T]) -> T:
        """Fallback 4: a value out of its permissible range halts the step, which is
        retried automatically (``retries.value_retries`` times); then critical_error."""
        retries = self.cfg.retries.value_retries
        for attempt in range(retries + 1):
            try:
                return step()
            except (DepthError, ValueRangeError) as exc:
                self.arm.stop()
                self.log.add("value_fault", what=what, attempt=attempt + 1, reason=str(exc))
                last = exc
        raise TaskFault(
            Outcome.CRITICAL_ERROR,
            f"{what}: value out of range after {retries} automated retr"
            f"{'y' if retries == 1 else 'ies'}: {last}",
        )

    def _detect_with_retries(self, result: AttemptResult, item: str, *, near: bool) -> Detection:
        """Fallback 2: on a failed detection re-position and retry; then item_absent."""
        attempts = self.cfg.retries.detection_attempts
        last = ""
        for k in range(attempts):
            try:
                return self._detect(result, item, coarse=not near)
            except PerceptionError as exc:
                last = str(exc)
                self.log.add("fallback", what="detection", attempt=k + 1, reason=last)
                if k + 1 < attempts:
                    self._reposition(k, near=near)
        raise TaskFault(Outcome.ITEM_ABSENT, f"{item} not found after {attempts} views: {last}")

    def _reposition(self, k: int, *, near: bool) -> None:
        """Move the base sideways to an alternative viewpoint (alternating sides); a far
        view also moves ``retries.far_retry_approach_m`` closer (along the base's
        heading, which faces the shelf at the start pose), so small items grow."""
        p = self.base.pose()
        step = 0.15 * (1 if k % 2 == 0 else -1) * (k // 2 + 1)
        ahead = 0.0 if near else self.cfg.retries.far_retry_approach_m
        c, s = np.cos(p.yaw), np.sin(p.yaw)
        self._move_base(BasePose(p.x - s * step + c * ahead, p.y + c * step + s * ahead, p.yaw))

    def pose_summary(self, grasp: Grasp) -> dict[str, Any]:
        return {
            "command": matrix_to_pose(grasp.tcp2base).tolist(),
            "strategy": grasp.strategy,
            "posture": grasp.posture,
        }
