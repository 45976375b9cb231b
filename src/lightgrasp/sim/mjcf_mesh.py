"""MJCF of a mesh part: the textured visual mesh, its convex collision pieces and the
body's inertia from the mesh volume (used by :mod:`lightgrasp.sim.mjcf_world`).

Per mesh part ``k`` of item ``NAME``: assets ``mesh_NAME_k`` (the visual mesh with its
texture coordinates), ``hull_NAME_k_j`` (convex pieces), texture ``mtex_NAME_k`` and
material ``mmat_NAME_k``; geoms ``item:NAME:k`` (visual, group 1, no contact) and
``item:NAME:k:hullj`` (collision, group 3, transparent: never drawn nor segmented, so
the segmentation render shows the textured mesh, one instance per item).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from lightgrasp.config.items import ItemSpec, ShapePart
from lightgrasp.sim.meshes import MeshData, load_mesh
from lightgrasp.sim.shapes import part_rotation, quat_from_matrix

_ITEM = 'contype="2" conaffinity="7"'
_VISUAL = 'contype="0" conaffinity="0" group="1"'
_HULL = 'group="3" rgba="0.5 0.5 0.5 0"'


def _arr(a: ArrayLike, digits: int = 7) -> str:
    return " ".join(f"{float(x):.{digits}g}" for x in np.asarray(a).ravel())


def mesh_part_xml(
    spec: ItemSpec, k: int, part: ShapePart, assets: dict[str, bytes], defs: list[str]
) -> str:
    """The geoms of mesh part ``k``; its assets go into ``assets`` (files) / ``defs``."""
    assert part.mesh is not None
    mesh = load_mesh(part.mesh)
    tag = f"{spec.name}_{k}"
    pose = f'pos="{_arr(part.pos, 10)}" quat="{_arr(quat_from_matrix(part_rotation(part)), 10)}"'
    tc = f' texcoord="{_arr(mesh.texcoords, 6)}"' if mesh.texcoords is not None else ""
    defs.append(
        f'<mesh name="mesh_{tag}" vertex="{_arr(mesh.vertices)}" face="{_arr(mesh.faces)}"'
        f'{tc} inertia="shell"/>'
    )
    look = _look(tag, part, mesh, assets, defs)
    geoms = [f'<geom name="item:{spec.name}:{k}" type="mesh" mesh="mesh_{tag}" {pose} {look} '
             f'{_VISUAL} mass="0"/>']  # fmt: skip
    if part.collide:
        fr = part.friction if part.friction is not None else spec.friction
        for j, hull in enumerate(mesh.hulls):
            defs.append(f'<mesh name="hull_{tag}_{j}" vertex="{_arr(hull)}"/>')
            geoms.append(
                f'<geom name="item:{spec.name}:{k}:hull{j}" type="mesh" mesh="hull_{tag}_{j}" '
                f'{pose} {_HULL} {_ITEM} friction="{fr} 0.005 0.001" condim="6"/>'
            )
    return "".join(geoms)


def _look(
    tag: str, part: ShapePart, mesh: MeshData, assets: dict[str, bytes], defs: list[str]
) -> str:
    """The visual's ``material=`` (texture) or ``rgba=`` (the MTL colour, else the part's)."""
    if mesh.texture_png is not None and mesh.texcoords is not None:
        assets[f"mtex_{tag}.png"] = mesh.texture_png
        defs.append(
            f'<texture name="mtex_{tag}" type="2d" file="mtex_{tag}.png"/>'
            f'<material name="mmat_{tag}" texture="mtex_{tag}" specular="0.25" shininess="0.3"/>'
        )
        return f'material="mmat_{tag}"'
    rgba = mesh.rgba if mesh.rgba is not None and mesh.rgba != (1.0, 1.0, 1.0, 1.0) else part.rgba
    return f'rgba="{_arr(rgba, 6)}"'


def mesh_inertial_xml(spec: ItemSpec) -> str:
    """``<inertial>`` of an item whose colliding part is a mesh ("" otherwise): the
    item's mass with the mesh's centre of mass and inertia, in the body frame."""
    part = next((p for p in spec.collision_parts if p.mesh is not None), None)
    if part is None:
        return ""
    mesh = load_mesh(part.mesh)  # type: ignore[arg-type]
    R = part_rotation(part)
    com = np.asarray(part.pos) + R @ mesh.com
    inertia = R @ mesh.inertia_for(spec.mass_kg) @ R.T
    full = [inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2],
            inertia[1, 2]]  # fmt: skip
    return (
        f'<inertial pos="{_arr(com, 10)}" mass="{spec.mass_kg:.8g}" '
        f'fullinertia="{_arr(full, 10)}"/>'
    )
