"""``SimWorld``: the benchmark world in MuJoCo, with the robot's devices attached.

One ``MjModel`` / ``MjData`` holds the mobile manipulator, the shelf, the delivery
table and the scene's items. ``world.arm``, ``world.gripper``, ``world.base`` and
``world.camera`` implement the hardware protocols; every blocking motion steps the
physics, so the arm and a held item feel the base's accelerations, and items are held
by pad friction only (no welds).

Ground truth for the benchmark is read from the simulator state, never from the
planner: ``item_pose``, ``item_on_shelf``, ``delivered``, ``dropped`` (any contact with
the floor or a board below the grasp board, tracked while stepping), ``in_gripper``
(both pads touch the item).

Determinism: MuJoCo steps deterministically on one thread, the scene comes from a seed,
and the depth noise uses its own seeded generator: the same inputs give the same qpos.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from lightgrasp.config.items import ItemCatalogue
from lightgrasp.config.robot import RobotConfig
from lightgrasp.config.world import WorldConfig
from lightgrasp.errors import InputError
from lightgrasp.hardware.protocols import BasePose
from lightgrasp.kinematics import arm_from_config, check_joints
from lightgrasp.sim.camera import DepthNoise, SimCamera
from lightgrasp.sim.devices import SimArm, SimBase, SimGripper
from lightgrasp.sim.mjcf_robot import FINGER_TRAVEL
from lightgrasp.sim.mjcf_world import FAULT_PARK, build_model_xml, item_body_name
from lightgrasp.sim.scene import SceneSpec

MONITOR_EVERY = 5
"""Steps between contact checks (drops, arm collisions): 10 ms at the default step."""

REST_LIN_SPEED = 0.02  # m/s: below this (and REST_ANG_SPEED) an item is at rest
REST_ANG_SPEED = 0.3  # rad/s
UPRIGHT_COS = math.cos(math.radians(25.0))


@dataclass(frozen=True)
class ContactEvent:
    """A robot link or gripper body (not a pad) pressed on something too hard."""

    robot_geom: str
    other_geom: str
    force_n: float
    time_s: float


def _never() -> bool:
    return False


class SimWorld:
    """The simulated benchmark world.

    ``q_init`` (default: ``world_cfg.robot.observe_q``) and ``base_pose`` (default: the
    start pose) set the robot; the world then settles for ``settle_s`` seconds so the
    items rest on the board.
    """

    def __init__(
        self,
        robot_cfg: RobotConfig,
        world_cfg: WorldConfig,
        catalogue: ItemCatalogue,
        scene: SceneSpec,
        *,
        q_init: np.ndarray | None = None,
        base_pose: BasePose | None = None,
        render_shadows: bool = False,
        depth_noise: DepthNoise | None = None,
        settle_s: float = 0.3,
    ) -> None:
        self.robot_cfg = robot_cfg
        self.world_cfg = world_cfg
        self.catalogue = catalogue
        self.scene = scene
        self.arm_model = arm_from_config(robot_cfg.arm)
        xml, assets = build_model_xml(robot_cfg, world_cfg, catalogue, scene)
        self.model = mujoco.MjModel.from_xml_string(xml, assets)
        self.data = mujoco.MjData(self.model)
        self.dt = float(self.model.opt.timestep)
        self._index()
        self._dropped = np.zeros(len(scene.items), dtype=bool)
        self._contact_event: ContactEvent | None = None
        self._force_buf = np.zeros(6)
        self._steps = 0

        q0 = check_joints(world_cfg.robot.observe_q if q_init is None else q_init)
        start = world_cfg.robot.start
        bp = base_pose if base_pose is not None else BasePose(start.x, start.y, start.yaw)
        d = self.data
        d.qpos[self.arm_qadr] = q0
        d.qpos[self.base_qadr] = (bp.x, bp.y, bp.yaw)
        d.qpos[self.finger_qadr] = FINGER_TRAVEL
        d.ctrl[self.arm_p_act] = q0
        d.ctrl[self.base_p_act] = (bp.x, bp.y, bp.yaw)
        d.ctrl[self.grip_act] = FINGER_TRAVEL
        mujoco.mj_forward(self.model, d)

        self._hooks: list[Callable[[SimWorld], None]] = []
        self._halt_requested: Callable[[], bool] = _never
        self.arm = SimArm(self)
        self.gripper = SimGripper(self)
        self.base = SimBase(self)
        self.camera = SimCamera(self, depth_noise=depth_noise, shadows=render_shadows)
        self.gripper.set_force_limit(robot_cfg.gripper.default_force_n)
        if settle_s > 0:
            self.step(int(round(settle_s / self.dt)))

    # ------------------------------------------------------------------ model index
    def _index(self) -> None:
        m = self.model

        def jq(name: str) -> int:
            return int(m.jnt_qposadr[m.joint(name).id])

        def jd(name: str) -> int:
            return int(m.jnt_dofadr[m.joint(name).id])

        def act(name: str) -> int:
            return int(m.actuator(name).id)

        arm_j = [f"j{i}" for i in range(1, 7)]
        base_j = ["base_x", "base_y", "base_yaw"]
        self.arm_qadr = np.array([jq(j) for j in arm_j])
        self.arm_dadr = np.array([jd(j) for j in arm_j])
        self.arm_p_act = np.array([act(f"arm_p{i}") for i in range(1, 7)])
        self.arm_v_act = np.array([act(f"arm_v{i}") for i in range(1, 7)])
        self.base_qadr = np.array([jq(j) for j in base_j])
        self.base_dadr = np.array([jd(j) for j in base_j])
        self.base_p_act = np.array([act(f"{j}_p") for j in base_j])
        self.base_v_act = np.array([act(f"{j}_v") for j in base_j])
        self.finger_qadr = np.array([jq("finger_a"), jq("finger_b")])
        self.finger_dadr = np.array([jd("finger_a"), jd("finger_b")])
        self.grip_act = act("grip")

        ng = m.ngeom
        self.geom_item = np.full(ng, -1, dtype=np.int64)
        self.item_body = {}
        self.item_qadr = {}
        self.item_dadr = {}
        for k, placed in enumerate(self.scene.items):
            bid = m.body(item_body_name(placed.name)).id
            self.item_body[placed.name] = bid
            jid = m.body_jntadr[bid]
            self.item_qadr[placed.name] = int(m.jnt_qposadr[jid])
            self.item_dadr[placed.name] = int(m.jnt_dofadr[jid])
            self.geom_item[m.geom_bodyid == bid] = k
        self.item_index = {p.name: k for k, p in enumerate(self.scene.items)}
        self.geom_floorlike = np.zeros(ng, dtype=bool)
        self.geom_floorlike[m.geom("floor").id] = True
        for k in range(self.world_cfg.shelf.grasp_board):
            self.geom_floorlike[m.geom(f"shelf_board{k}").id] = True
        self.pad_a = m.geom("finger_a_pad").id
        self.pad_b = m.geom("finger_b_pad").id
        robot = (m.geom_contype == 4) & (m.geom_conaffinity == 3)
        robot[[self.pad_a, self.pad_b]] = False
        self.geom_monitored = robot
        self.geom_is_pad = np.zeros(ng, dtype=bool)
        self.geom_is_pad[[self.pad_a, self.pad_b]] = True
        self.grasp_board_geom = m.geom(f"shelf_board{self.world_cfg.shelf.grasp_board}").id
        self.table_geom = m.geom("table_top").id
        self.item_collision_geoms = {
            p.name: np.flatnonzero((self.geom_item == k) & (m.geom_contype > 0))
            for k, p in enumerate(self.scene.items)
        }

    # ------------------------------------------------------------------ stepping
    @property
    def sim_time(self) -> float:
        return float(self.data.time)

    def step(self, n: int = 1) -> None:
        """Advance the physics ``n`` steps with the current actuator commands."""
        m, d = self.model, self.data
        for _ in range(int(n)):
            mujoco.mj_step(m, d)
            self._steps += 1
            if self._steps % MONITOR_EVERY == 0:
                if d.ncon:
                    self._monitor()
                for hook in self._hooks:
                    hook(self)

    def step_seconds(self, seconds: float) -> None:
        self.step(int(round(seconds / self.dt)))

    def _monitor(self) -> None:
        d = self.data
        geom = d.contact.geom[: d.ncon]
        g1, g2 = geom[:, 0], geom[:, 1]
        i1, i2 = self.geom_item[g1], self.geom_item[g2]
        fl1, fl2 = self.geom_floorlike[g1], self.geom_floorlike[g2]
        hit = ((i1 >= 0) & fl2) | ((i2 >= 0) & fl1)
        if hit.any():
            self._dropped[np.maximum(i1, i2)[hit]] = True
        mon = self.geom_monitored[g1] | self.geom_monitored[g2]
        # the finger pads may press on items (that is grasping), not on anything else
        pad1, pad2 = self.geom_is_pad[g1], self.geom_is_pad[g2]
        mon |= (pad1 & (i2 < 0)) | (pad2 & (i1 < 0))
        if mon.any():
            limit = self.world_cfg.sim.contact_force_limit_n
            for c in np.flatnonzero(mon):
                mujoco.mj_contactForce(self.model, d, int(c), self._force_buf)
                f = abs(float(self._force_buf[0]))
                if f > limit and (self._contact_event is None or f > self._contact_event.force_n):
                    a, b = int(g1[c]), int(g2[c])
                    if not (self.geom_monitored[a] or self.geom_is_pad[a]):
                        a, b = b, a
                    self._contact_event = ContactEvent(
                        self.model.geom(a).name, self.model.geom(b).name, f, self.sim_time
                    )

    def set_robot_pose(self, base: BasePose, q: np.ndarray, *, refresh: bool = True) -> None:
        """Put the base at ``base`` and the arm at joints ``q`` without physics (rendering a
        view); ``refresh`` recomputes the kinematics and cameras at once."""
        q = np.asarray(q, dtype=float)
        if q.shape != (6,) or not np.all(np.isfinite(q)):
            raise InputError(f"arm joints must be 6 finite values, got {q!r}")
        self.data.qpos[self.base_qadr] = (base.x, base.y, base.yaw)
        self.data.qpos[self.arm_qadr] = q
        if refresh:
            self.refresh()

    def watch_halt(self, requested: Callable[[], bool]) -> None:
        """The arm, gripper and base poll ``requested()`` between physics steps and stop
        where they are once it is true (the task's halt signal, set from any thread)."""
        self._halt_requested = requested

    def halt_requested(self) -> bool:
        return self._halt_requested()

    # ------------------------------------------------------------------ fault hooks
    def add_step_hook(self, hook: Callable[[SimWorld], None]) -> None:
        """Call ``hook(world)`` every few physics steps (fault injection, probes)."""
        self._hooks.append(hook)

    def place_fault_body(self, name: str, position: np.ndarray | None) -> None:
        """Move the mocap body ``fault_obstacle`` / ``fault_occluder`` to ``position``
        (world, m), or park it far away with None."""
        m = self.model
        bid = m.body(name).id
        mid = int(m.body_mocapid[bid])
        if mid < 0:
            raise InputError(f"{name} is not a fault body")
        pos = np.asarray(FAULT_PARK if position is None else position, dtype=float)
        self.data.mocap_pos[mid] = pos
        mujoco.mj_kinematics(m, self.data)

    def take_contact_event(self) -> ContactEvent | None:
        """The strongest over-limit robot contact since the last call (then cleared)."""
        ev, self._contact_event = self._contact_event, None
        return ev

    def refresh(self) -> None:
        """Recompute positions (bodies, geoms, cameras) for the current qpos."""
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_camlight(self.model, self.data)

    # ------------------------------------------------------------------ ground truth
    def item_names(self) -> tuple[str, ...]:
        return self.scene.names()

    def _check_item(self, name: str) -> int:
        if name not in self.item_index:
            raise InputError(
                f"no item {name!r} in this world (items: {', '.join(self.item_names())})"
            )
        return self.item_index[name]

    def item_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """World position (3,) of the item frame origin and quaternion (w, x, y, z)."""
        self._check_item(name)
        a = self.item_qadr[name]
        q = self.data.qpos[a : a + 7]
        return q[:3].copy(), q[3:7].copy()

    def set_item_pose(self, name: str, position: np.ndarray, quat: np.ndarray) -> None:
        """Teleport an item (test and scenario helper); its velocity is zeroed."""
        self._check_item(name)
        a, v = self.item_qadr[name], self.item_dadr[name]
        self.data.qpos[a : a + 3] = position
        self.data.qpos[a + 3 : a + 7] = np.asarray(quat, dtype=float) / np.linalg.norm(quat)
        self.data.qvel[v : v + 6] = 0.0
        mujoco.mj_forward(self.model, self.data)

    def item_velocity(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """Linear (world) and angular velocity of the item's free joint."""
        self._check_item(name)
        v = self.item_dadr[name]
        return self.data.qvel[v : v + 3].copy(), self.data.qvel[v + 3 : v + 6].copy()

    def item_bounds(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """World axis-aligned bounds (lo, hi) of the item's colliding geoms."""
        self._check_item(name)
        self.refresh()
        m, d = self.model, self.data
        ids = self.item_collision_geoms[name]
        aabb = m.geom_aabb[ids]  # (n, 6): local centre, half sizes
        R = d.geom_xmat[ids].reshape(-1, 3, 3)
        c = d.geom_xpos[ids] + np.einsum("nij,nj->ni", R, aabb[:, :3])
        h = np.einsum("nij,nj->ni", np.abs(R), aabb[:, 3:])
        return (c - h).min(0), (c + h).max(0)

    def item_pose_class(self, name: str) -> str:
        """Pose class: "upright" when the item z axis is within 25 deg of vertical."""
        _, q = self.item_pose(name)
        w, x, y, _z = q
        zz = 1.0 - 2.0 * (x * x + y * y)  # world z component of the item z axis
        return "upright" if zz >= UPRIGHT_COS else "lying"

    def _at_rest(self, name: str) -> bool:
        v, w = self.item_velocity(name)
        return bool(np.linalg.norm(v) < REST_LIN_SPEED and np.linalg.norm(w) < REST_ANG_SPEED)

    def item_on_shelf(self, name: str) -> bool:
        """The item rests on the grasp board (within its area) and is not held."""
        lo, hi = self.item_bounds(name)
        s = self.world_cfg.shelf
        cx, cy = 0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])
        on_board = s.front_x <= cx <= s.front_x + s.depth and abs(cy - s.center_y) <= s.width / 2
        level = abs(lo[2] - s.grasp_board_top) < 0.015
        return bool(on_board and level and not self.in_gripper(name))

    def delivered(self, name: str) -> bool:
        """At rest on the table top inside the delivery zone, upright or in its shelf
        pose, not held, and never dropped."""
        if self.dropped(name) or self.in_gripper(name) or not self._at_rest(name):
            return False
        lo, hi = self.item_bounds(name)
        t = self.world_cfg.table
        cx, cy = 0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])
        if not t.in_zone(cx, cy) or abs(lo[2] - t.top_z) > 0.015:
            return False
        pose = self.item_pose_class(name)
        return pose == "upright" or pose == self.scene.get(name).pose

    def dropped(self, name: str) -> bool:
        """Touched the floor (or a board below the grasp board) at any time."""
        return bool(self._dropped[self._check_item(name)])

    def in_gripper(self, name: str) -> bool:
        """Both finger pads are in contact with the item."""
        k = self._check_item(name)
        d = self.data
        geom = d.contact.geom[: d.ncon]
        if not len(geom):
            return False
        items = self.geom_item[geom]
        touch_a = ((geom[:, 0] == self.pad_a) & (items[:, 1] == k)) | (
            (geom[:, 1] == self.pad_a) & (items[:, 0] == k)
        )
        touch_b = ((geom[:, 0] == self.pad_b) & (items[:, 1] == k)) | (
            (geom[:, 1] == self.pad_b) & (items[:, 0] == k)
        )
        return bool(touch_a.any() and touch_b.any())

    def held_item(self) -> str | None:
        """The item both pads touch, if any."""
        for name in self.item_names():
            if self.in_gripper(name):
                return name
        return None

    # ------------------------------------------------------------------ rendering
    def render_overview(self, width: int = 960, height: int = 540) -> np.ndarray:
        """RGB (H, W, 3) from a free camera showing the robot, the shelf and the table."""
        s, t = self.world_cfg.shelf, self.world_cfg.table
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.lookat[:] = (0.5 * (s.front_x + t.center_x), 0.5 * (s.center_y + t.center_y), 0.4)
        cam.distance = 0.95 * (s.front_x + s.depth - (t.center_x - t.size_x / 2)) + 1.0
        cam.azimuth = 65.0
        cam.elevation = -28.0
        return self.camera.render_free(cam, width, height)

    def render_item_closeup(
        self, name: str, width: int = 480, height: int = 480, distance: float = 0.45
    ) -> np.ndarray:
        """RGB view of one item from the robot's side, slightly above."""
        lo, hi = self.item_bounds(name)
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.lookat[:] = 0.5 * (lo + hi)
        cam.distance = distance
        cam.azimuth = 0.0
        cam.elevation = -20.0
        return self.camera.render_free(cam, width, height)

    def close(self) -> None:
        """Free the renderers (GL contexts)."""
        self.camera.close()

    def __enter__(self) -> SimWorld:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
