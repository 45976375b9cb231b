"""Mesh items: import an OBJ / STL / MuJoCo XML asset, its convex decomposition and its
mass properties (``trimesh``; ``coacd`` for the decomposition when installed).

:func:`load_mesh` turns a catalogue :class:`~lightgrasp.config.shapes.MeshRef` into a
frozen :class:`MeshData` in the part frame (metres): the scaled vertices moved so that
the bottom centre of their bounding box is the origin, the faces, the texture
coordinates and PNG texture (OBJ + MTL), the convex pieces that collide in MuJoCo, and
the volume, centre of mass and inertia. Results are cached per file version in the
process, and the decompositions on disk (``$LIGHTGRASP_CACHE`` or
``~/.cache/lightgrasp``) because CoACD takes about a second per mesh.
"""

from __future__ import annotations

import functools
import hashlib
import io
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from lightgrasp.config.shapes import MeshRef
from lightgrasp.errors import InputError

MAX_FACES = 200_000
MAX_HULLS = 16
_CACHE_VERSION = "1"


@dataclass(frozen=True, eq=False)
class MeshData:
    """A loaded mesh part (part frame, metres; see the module docstring).

    ``texcoords`` are per vertex (n, 2) in MuJoCo's convention (v down the image);
    ``hulls`` are the vertex sets (k, 3) of the convex pieces; ``inertia`` is the
    inertia tensor about ``com`` for a density of 1 kg/m^3 (scale by mass / volume).
    ``collision`` says what made the hulls ("coacd" or "hulls"); ``mass_from`` says
    which volume gives the mass properties ("mesh" when the mesh is closed, else
    "hulls").
    """

    vertices: np.ndarray
    faces: np.ndarray
    texcoords: np.ndarray | None
    texture_png: bytes | None
    rgba: tuple[float, float, float, float] | None
    hulls: tuple[np.ndarray, ...]
    volume: float
    com: np.ndarray
    inertia: np.ndarray
    collision: str
    mass_from: str

    def inertia_for(self, mass_kg: float) -> np.ndarray:
        """Inertia tensor (3, 3) about the centre of mass for the given mass."""
        return self.inertia * (mass_kg / self.volume)

    @property
    def extent(self) -> np.ndarray:
        """Full sizes (3,) of the bounding box in the part frame (metres)."""
        return self.vertices.max(0) - self.vertices.min(0)


def load_mesh(ref: MeshRef) -> MeshData:
    """The mesh of ``ref``; :class:`InputError` when it cannot be read or is unusable."""
    p = Path(ref.path)
    if not p.is_file():
        raise InputError(f"mesh file not found: {p}")
    st = p.stat()
    return _load(str(p), float(ref.scale), ref.collision, (st.st_mtime_ns, st.st_size))


def _trimesh() -> Any:
    try:
        import trimesh
    except ImportError:
        raise InputError(
            "mesh items need trimesh: pip install -e '.[mesh]' (trimesh, coacd, pillow)"
        ) from None
    return trimesh


@functools.lru_cache(maxsize=64)
def _load(path: str, scale: float, collision: str, _stamp: tuple[int, int]) -> MeshData:
    trimesh = _trimesh()
    mesh, texture, rgba = _read(Path(path))
    if len(mesh.faces) == 0 or len(mesh.faces) > MAX_FACES:
        raise InputError(f"{path}: expected 1..{MAX_FACES} triangles, got {len(mesh.faces)}")
    V = np.asarray(mesh.vertices, dtype=float) * scale
    if not np.all(np.isfinite(V)):
        raise InputError(f"{path}: vertices are not finite")
    lo, hi = V.min(0), V.max(0)
    if np.any(hi - lo < 1e-4):
        raise InputError(f"{path}: the scaled mesh is flat ({_mm(hi - lo)} mm); check scale")
    V = V - np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, lo[2]])
    F = np.asarray(mesh.faces, dtype=np.int64)
    uv = _texcoords(mesh) if texture is not None else None
    closed = trimesh.Trimesh(V, F, process=True)
    closed.merge_vertices(merge_tex=True, merge_norm=True)
    closed.update_faces(closed.nondegenerate_faces())
    hulls, made_by = _hulls(closed, collision)
    vol, com, inertia, source = _mass_properties(closed, hulls)
    for a in (V, F, uv, com, inertia, *hulls):
        if a is not None:
            a.setflags(write=False)  # shared through the cache
    return MeshData(V, F, uv, texture if uv is not None else None, rgba, hulls, vol, com,
                    inertia, made_by, source)  # fmt: skip


def _mm(v: np.ndarray) -> str:
    return " x ".join(f"{1000.0 * x:.1f}" for x in v)


# ----------------------------------------------------------------------- reading
def _read(path: Path) -> tuple[Any, bytes | None, tuple[float, float, float, float] | None]:
    """(trimesh.Trimesh, PNG texture or None, diffuse RGBA or None) of an asset file."""
    if path.suffix.lower() == ".xml":
        return _read_mjcf(path)
    mesh = _trimesh_load(path)
    texture, rgba = _visual(mesh)
    return mesh, texture, rgba


def _trimesh_load(path: Path) -> Any:
    trimesh = _trimesh()
    try:
        loaded = trimesh.load(str(path), force="mesh", process=False)
    except Exception as exc:  # trimesh raises many kinds on a bad file
        raise InputError(f"cannot read mesh {path}: {exc}") from None
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.vertices) == 0:
        raise InputError(f"cannot read mesh {path}: no triangles found")
    return loaded


def _visual(mesh: Any) -> tuple[bytes | None, tuple[float, float, float, float] | None]:
    """The mesh's texture image as PNG bytes and its material's diffuse colour."""
    visual = getattr(mesh, "visual", None)
    material = getattr(visual, "material", None)
    if material is None:
        return None, None
    rgba = None
    main = getattr(material, "main_color", None)
    if main is not None:
        rgba = tuple(float(c) / 255.0 for c in np.asarray(main)[:4])
    image = getattr(material, "image", None)
    if image is None:
        image = getattr(material, "baseColorTexture", None)
    if image is None or getattr(visual, "uv", None) is None:
        return None, rgba  # type: ignore[return-value]
    buf = io.BytesIO()
    image.convert("RGB").save(buf, format="PNG")
    return buf.getvalue(), rgba  # type: ignore[return-value]


def _texcoords(mesh: Any) -> np.ndarray | None:
    uv = getattr(mesh.visual, "uv", None)
    if uv is None or len(uv) != len(mesh.vertices):
        return None
    uv = np.asarray(uv, dtype=float)
    return np.column_stack([uv[:, 0], 1.0 - uv[:, 1]])  # OBJ v points up the image


def _read_mjcf(path: Path) -> tuple[Any, bytes | None, tuple[float, float, float, float] | None]:
    """A MuJoCo XML asset: its ``<mesh file=...>`` entries (``scale`` honoured, paths
    relative to ``compiler meshdir`` / ``assetdir``), joined; the texture of a single
    OBJ mesh is kept."""
    import xml.etree.ElementTree as ET

    import trimesh

    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise InputError(f"cannot read MuJoCo XML {path}: {exc}") from None
    comp = root.find("compiler")
    folder = "" if comp is None else comp.get("meshdir", comp.get("assetdir", ""))
    base = path.parent / folder
    meshes, texture, rgba = [], None, None
    for el in root.iter("mesh"):
        if el.get("file") is None:
            continue
        m = _trimesh_load(base / el.get("file", ""))
        s = np.array([float(x) for x in el.get("scale", "1 1 1").split()])
        m.vertices = np.asarray(m.vertices) * s
        meshes.append(m)
    if not meshes:
        raise InputError(f"{path}: no <mesh file=...> asset in the MuJoCo XML")
    if len(meshes) == 1:
        texture, rgba = _visual(meshes[0])
        return meshes[0], texture, rgba
    return trimesh.util.concatenate(meshes), None, None


# ----------------------------------------------------------------------- collision
def coacd_available() -> bool:
    try:
        import coacd  # noqa: F401
    except ImportError:
        return False
    return True


def _hulls(mesh: Any, collision: str) -> tuple[tuple[np.ndarray, ...], str]:
    """The convex pieces and what made them ("coacd" or "hulls")."""
    method = collision
    if collision == "auto":
        method = "coacd" if coacd_available() else "hulls"
    elif collision == "coacd" and not coacd_available():
        raise InputError("collision: coacd needs the coacd package (pip install coacd)")
    key = hashlib.sha256(
        b"|".join(
            [
                _CACHE_VERSION.encode(),
                method.encode(),
                mesh.vertices.tobytes(),
                mesh.faces.tobytes(),
            ]
        )  # fmt: skip
    ).hexdigest()
    cached = _cache_read(key)
    if cached is None:
        cached = _coacd(mesh) if method == "coacd" else _piece_hulls(mesh)
        _cache_write(key, cached)
    return cached, method


def _coacd(mesh: Any) -> tuple[np.ndarray, ...]:
    import coacd

    coacd.set_log_level("error")
    parts = coacd.run_coacd(
        coacd.Mesh(np.asarray(mesh.vertices), np.asarray(mesh.faces)),
        threshold=0.06,
        max_convex_hull=MAX_HULLS,
        resolution=800,
        mcts_iterations=60,
        mcts_max_depth=2,
        mcts_nodes=12,
        seed=0,
    )
    return _clean([np.asarray(v, dtype=float) for v, _f in parts])


def _piece_hulls(mesh: Any) -> tuple[np.ndarray, ...]:
    """One convex hull per connected piece of the mesh (the largest ``MAX_HULLS``)."""
    pieces = mesh.split(only_watertight=False) if len(mesh.faces) else []
    pieces = sorted(pieces or [mesh], key=lambda m: -float(np.prod(m.extents)))[:MAX_HULLS]
    return _clean([np.asarray(p.convex_hull.vertices, dtype=float) for p in pieces])


def _clean(hulls: list[np.ndarray]) -> tuple[np.ndarray, ...]:
    """Drop pieces too thin to be a MuJoCo convex mesh (under 4 points or flat)."""
    kept = []
    for h in hulls:
        if len(h) >= 4 and np.linalg.matrix_rank(h - h.mean(0), tol=1e-6) == 3:
            kept.append(h)
    if not kept:
        raise InputError("the mesh has no solid part to collide with (flat or empty)")
    return tuple(kept)


def _cache_dir() -> Path:
    return Path(os.environ.get("LIGHTGRASP_CACHE") or Path.home() / ".cache" / "lightgrasp")


def _cache_read(key: str) -> tuple[np.ndarray, ...] | None:
    f = _cache_dir() / "meshes" / f"{key}.npz"
    try:
        with np.load(f) as z:
            return tuple(z[k] for k in sorted(z.files, key=int))
    except (OSError, ValueError, KeyError):
        return None


def _cache_write(key: str, hulls: tuple[np.ndarray, ...]) -> None:
    d = _cache_dir() / "meshes"
    try:
        d.mkdir(parents=True, exist_ok=True)
        tmp = d / f"{key}.{os.getpid()}.tmp.npz"
        arrays: dict[str, Any] = {str(k): h for k, h in enumerate(hulls)}
        np.savez(tmp, **arrays)
        os.replace(tmp, d / f"{key}.npz")
    except OSError:
        pass  # a read-only home: decompose again next time


# ----------------------------------------------------------------------- mass
def _mass_properties(
    closed: Any, hulls: tuple[np.ndarray, ...]
) -> tuple[float, np.ndarray, np.ndarray, str]:
    """(volume, com, unit-density inertia about com, source) of the closed mesh, or of
    the convex pieces (overlaps counted twice) when the mesh is open."""
    import trimesh

    if closed.is_watertight and closed.volume < 0:
        closed.invert()  # faces wound inwards
    if closed.is_watertight and closed.volume > 1e-9:
        mp = closed.mass_properties
        return (
            float(mp.volume),
            np.array(mp.center_mass, dtype=float),
            np.array(mp.inertia, dtype=float),
            "mesh",
        )
    pieces = [trimesh.convex.convex_hull(h) for h in hulls]
    joined: Any = trimesh.util.concatenate(pieces)
    mp = joined.mass_properties
    if mp.volume <= 0:
        raise InputError("the mesh encloses no volume: cannot derive its inertia")
    return (
        float(mp.volume),
        np.array(mp.center_mass, dtype=float),
        np.array(mp.inertia, dtype=float),
        "hulls",
    )
