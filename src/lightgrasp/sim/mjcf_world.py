"""MJCF of the world (floor, lights, shelf, delivery table, items) and the whole model.

:func:`build_model_xml` returns the XML string and the texture assets (PNG bytes) for
``mujoco.MjModel.from_xml_string(xml, assets)``. Names used by the simulator:
``floor``, ``shelf_board{k}`` (``k`` = index in ``world.shelf.board_tops``),
``table_top``, item bodies ``item:<name>`` with geoms ``item:<name>:<k>`` (a mesh part
adds its collision pieces ``item:<name>:<k>:hull<j>``, :mod:`lightgrasp.sim.mjcf_mesh`).
"""

from __future__ import annotations

import numpy as np

from lightgrasp.config.items import ItemCatalogue, ItemSpec
from lightgrasp.config.robot import RobotConfig
from lightgrasp.config.world import WorldConfig
from lightgrasp.sim.mjcf_mesh import mesh_inertial_xml, mesh_part_xml
from lightgrasp.sim.mjcf_robot import (
    robot_actuators_xml,
    robot_body_xml,
    robot_extras_xml,
)
from lightgrasp.sim.scene import PlacedItem, SceneSpec
from lightgrasp.sim.shapes import part_masses, part_rotation, quat_from_matrix
from lightgrasp.sim.textures import label_png

_STATIC = 'contype="1" conaffinity="0"'
_ITEM = 'contype="2" conaffinity="7"'
_VISUAL = 'contype="0" conaffinity="0" group="1"'
MAX_RENDER = (1920, 1080)


def item_body_name(name: str) -> str:
    return f"item:{name}"


def _f(v: object) -> str:
    return " ".join(f"{float(x):.10g}" for x in v)  # type: ignore[attr-defined]


def _rgba(c: tuple[float, ...]) -> str:
    return _f(c)


def _box(
    name: str,
    centre: tuple[float, float, float],
    half: tuple[float, float, float],
    rgba: tuple[float, ...],
    cls: str = _STATIC,
    extra: str = "",
) -> str:
    return (
        f'<geom name="{name}" type="box" pos="{_f(centre)}" size="{_f(half)}" '
        f'rgba="{_rgba(rgba)}" {cls} {extra}/>'
    )


def _shelf_xml(world: WorldConfig) -> str:
    s = world.shelf
    t = s.board_thickness
    cx = s.front_x + s.depth / 2
    inner_w = s.width - 2 * t
    out = []
    for k, top in enumerate(s.board_tops):
        out.append(
            _box(
                f"shelf_board{k}",
                (cx, s.center_y, top - t / 2),
                (s.depth / 2, inner_w / 2, t / 2),
                s.rgba,
                extra='friction="0.5"',
            )
        )
        # front edge strip, a shade darker, so the board edge reads in the images
        dark = tuple(c * 0.7 for c in s.rgba[:3]) + (1.0,)
        out.append(
            _box(
                f"shelf_edge{k}",
                (s.front_x - 0.001, s.center_y, top - t / 2),
                (0.001, inner_w / 2, t / 2),
                dark,
                _VISUAL,
            )
        )
    for side, y in (
        ("left", s.center_y + s.width / 2 - t / 2),
        ("right", s.center_y - s.width / 2 + t / 2),
    ):
        out.append(
            _box(
                f"shelf_side_{side}",
                (cx, y, s.height / 2),
                (s.depth / 2, t / 2, s.height / 2),
                s.rgba,
            )
        )
    back = tuple(c * 0.85 for c in s.rgba[:3]) + (1.0,)
    out.append(
        _box(
            "shelf_back",
            (s.front_x + s.depth - t / 2, s.center_y, s.height / 2),
            (t / 2, inner_w / 2, s.height / 2),
            back,
        )
    )
    return "".join(out)


def _table_xml(world: WorldConfig) -> str:
    tb = world.table
    t = 0.03
    out = [
        _box(
            "table_top",
            (tb.center_x, tb.center_y, tb.height - t / 2),
            (tb.size_x / 2, tb.size_y / 2, t / 2),
            tb.rgba,
            extra='friction="0.6"',
        )
    ]
    leg_h = (tb.height - t) / 2
    for k, (sx, sy) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)]):
        x = tb.center_x + sx * (tb.size_x / 2 - 0.04)
        y = tb.center_y + sy * (tb.size_y / 2 - 0.04)
        out.append(
            _box(f"table_leg{k}", (x, y, leg_h), (0.025, 0.025, leg_h), (0.35, 0.35, 0.37, 1.0))
        )
    zx, zy = tb.zone_x, tb.zone_y
    out.append(
        _box(
            "delivery_zone",
            (0.5 * sum(zx), 0.5 * sum(zy), tb.height + 0.0005),
            ((zx[1] - zx[0]) / 2, (zy[1] - zy[0]) / 2, 0.0005),
            (0.2, 0.7, 0.3, 1.0),
            _VISUAL,
        )
    )
    for k, (x, y) in enumerate(tb.slots):
        out.append(
            f'<geom name="slot{k}" type="cylinder" size="0.02 0.0006" '
            f'pos="{x:.6g} {y:.6g} {tb.height + 0.0006:.6g}" rgba="0.9 0.95 0.9 1" '
            f"{_VISUAL}/>"
        )
    return "".join(out)


def _item_xml(
    spec: ItemSpec, placed: PlacedItem, assets: dict[str, bytes], materials: list[str]
) -> str:
    masses = part_masses(spec)
    geoms = []
    for k, (part, mass) in enumerate(zip(spec.parts, masses, strict=True)):
        if part.mesh is not None:
            geoms.append(mesh_part_xml(spec, k, part, assets, materials))
            continue
        name = f"item:{spec.name}:{k}"
        size = _f(part.size)
        quat = _f(quat_from_matrix(part_rotation(part)))
        look = f'rgba="{_rgba(part.rgba)}"'
        if part.label is not None and part.label.pattern != "plain":
            tex = f"tex_{spec.name}_{k}"
            assets[f"{tex}.png"] = label_png(part, part.label)
            materials.append(
                f'<texture name="{tex}" type="2d" file="{tex}.png"/>'
                f'<material name="mat_{spec.name}_{k}" texture="{tex}" specular="0.2" '
                f'shininess="0.3"/>'
            )
            look = f'material="mat_{spec.name}_{k}"'
        else:
            materials.append("")
        if part.collide:
            fr = part.friction if part.friction is not None else spec.friction
            # condim 6: sliding, torsional and rolling friction (a lying bottle on a real
            # table does not roll away on its own; without rolling friction it does here)
            cls = f'{_ITEM} mass="{mass:.8g}" friction="{fr} 0.005 0.001" condim="6"'
        else:
            cls = f'{_VISUAL} mass="0"'
        geoms.append(
            f'<geom name="{name}" type="{part.shape}" size="{size}" '
            f'pos="{_f(part.pos)}" quat="{quat}" {look} {cls}/>'
        )
    return (
        f'<body name="{item_body_name(spec.name)}" pos="{_f(placed.position)}" '
        f'quat="{_f(placed.quat)}"><freejoint name="{item_body_name(spec.name)}"/>'
        + mesh_inertial_xml(spec)
        + "".join(geoms)
        + "</body>"
    )


FAULT_PARK = (0.0, -30.0, -5.0)  # where the fault bodies wait, far below the floor


def _fault_bodies_xml() -> str:
    """Two mocap bodies for fault injection (``lightgrasp.sim.faults``): an obstacle the
    arm can run into and a board that hides an item from the camera. Parked far away."""
    park = " ".join(f"{v:g}" for v in FAULT_PARK)
    return (
        f'<body name="fault_obstacle" mocap="true" pos="{park}">'
        f'<geom name="fault_obstacle" type="box" size="0.03 0.06 0.08" rgba="0.9 0.1 0.1 1" '
        f"{_STATIC}/></body>"
        f'<body name="fault_occluder" mocap="true" pos="{park}">'
        f'<geom name="fault_occluder" type="box" size="0.005 0.35 0.20" '
        f'rgba="0.3 0.3 0.35 1" {_STATIC}/></body>'
    )


def build_model_xml(
    robot_cfg: RobotConfig,
    world_cfg: WorldConfig,
    catalogue: ItemCatalogue,
    scene: SceneSpec,
) -> tuple[str, dict[str, bytes]]:
    """The complete MJCF (robot at the origin; the simulator sets its start pose)."""
    sim = world_cfg.sim
    assets: dict[str, bytes] = {}
    materials: list[str] = []
    items_xml = "".join(_item_xml(catalogue.get(p.name), p, assets, materials) for p in scene.items)
    extent = float(np.hypot(world_cfg.shelf.front_x - world_cfg.table.center_x, 3.0))
    xml = f"""<mujoco model="lightgrasp_world">
<compiler angle="radian" autolimits="true"/>
<option timestep="{sim.timestep}" integrator="implicitfast" cone="elliptic"
        impratio="{sim.impratio}" noslip_iterations="0"/>
<size memory="64M"/>
<statistic extent="{extent:.4g}" center="0 0 0.6"/>
<visual>
  <global offwidth="{MAX_RENDER[0]}" offheight="{MAX_RENDER[1]}"/>
  <quality shadowsize="2048"/>
  <headlight ambient="0.35 0.35 0.35" diffuse="0.45 0.45 0.45" specular="0.05 0.05 0.05"/>
  <map znear="0.005" zfar="40"/>
</visual>
<asset>
  <texture name="floor_tex" type="2d" builtin="checker" rgb1="0.62 0.62 0.6"
           rgb2="0.55 0.55 0.53" width="256" height="256"/>
  <material name="floor_mat" texture="floor_tex" texrepeat="8 8" texuniform="true"/>
  <texture name="sky" type="skybox" builtin="gradient" rgb1="0.85 0.88 0.92"
           rgb2="0.55 0.6 0.68" width="64" height="64"/>
  {"".join(materials)}
</asset>
<worldbody>
  <light name="sun" directional="true" pos="0 0 4" dir="0.3 0.2 -1" diffuse="0.55 0.55 0.55"
         castshadow="true"/>
  <light name="fill" directional="true" pos="0 0 4" dir="-0.4 -0.3 -1"
         diffuse="0.25 0.25 0.25" castshadow="false"/>
  <geom name="floor" type="plane" size="0 0 0.05" material="floor_mat" {_STATIC}
        friction="0.8"/>
  {_shelf_xml(world_cfg)}
  {_table_xml(world_cfg)}
  {robot_body_xml(robot_cfg)}
  {items_xml}
  {_fault_bodies_xml()}
</worldbody>
{robot_extras_xml()}
{robot_actuators_xml()}
</mujoco>"""
    return xml, assets
