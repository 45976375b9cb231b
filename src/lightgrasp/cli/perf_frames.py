"""The frames ``lightgrasp perf`` times, and the near views' expected boxes.

For levels 1-3 (scene seed ``seed``): the far view from the start pose and the task's
aligned near view of up to three items, rendered with ``lightgrasp.sim`` in a child
process (so MuJoCo's memory is not in the measured RSS) and cached in
``~/.cache/lightgrasp/perf`` (``$XDG_CACHE_HOME``) keyed by seed. Each frame keeps its
camera pose in the arm base frame (``cam2base``) and the arm base in the world
(``arm2world``); a near view names its level's far view (``far_index``, -1 for a far
view), so that :func:`near_hints` can carry the far estimate into it as the task does.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from lightgrasp.errors import InputError
from lightgrasp.io import user_cache_dir

CACHE_VERSION = 2


def cache_dir(override: Path | None = None) -> Path:
    if override is not None:
        return override
    return user_cache_dir("perf")


def render_frames(path: Path, seed: int) -> None:
    """Render the perf frames and save them to ``path`` (.npz). Needs the sim extra."""
    from lightgrasp.config.items import load_item_catalogue
    from lightgrasp.config.robot import load_robot_config
    from lightgrasp.config.task import load_task_config
    from lightgrasp.config.world import load_world_config
    from lightgrasp.kinematics import arm_from_config
    from lightgrasp.sim import SimWorld, make_scene
    from lightgrasp.task.site import site_from_world

    rc, tc, wc, cat = (
        load_robot_config(),
        load_task_config(),
        load_world_config(),
        load_item_catalogue(),
    )
    site, arm_model = site_from_world(wc), arm_from_config(rc.arm)
    keys = ("rgb", "depth", "cam2base", "arm2world", "K", "item", "gt", "gt_target")
    out: dict[str, list[Any]] = {k: [] for k in (*keys, "far_index")}
    for level in (1, 2, 3):
        scene = make_scene(level, seed, cat, wc)
        with SimWorld(rc, wc, cat, scene, q_init=site.observe_q_array) as w:
            far = len(out["item"])
            _capture(w, rc, scene.names()[0], out)
            out["far_index"].append(-1)
            for name in scene.names()[:3]:
                if _to_near_view(w, name, site, tc, rc, arm_model):
                    _capture(w, rc, name, out)
                    out["far_index"].append(far)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    np.savez_compressed(tmp, **{k: np.asarray(v) for k, v in out.items()})  # type: ignore[arg-type]
    tmp.replace(path)


def _to_near_view(w: Any, name: str, site: Any, tc: Any, rc: Any, arm_model: Any) -> bool:
    """Put the robot in the task's aligned near view of ``name``; False when there is
    none (the item is skipped)."""
    from lightgrasp.errors import LightgraspError
    from lightgrasp.task.geometry import aligned_near_view

    lo, hi = w.item_bounds(name)
    try:
        view = aligned_near_view(
            0.5 * (lo + hi),
            shelf_yaw=site.shelf_yaw,
            alignment=tc.alignment,
            robot_cfg=rc,
            model=arm_model,
            q_near=site.observe_q_array,
            dy=0.0,
        )
    except LightgraspError:
        return False
    w.set_robot_pose(view.base, view.q)
    return True


def _capture(w: Any, rc: Any, name: str, out: dict[str, list[Any]]) -> None:
    from lightgrasp.task.geometry import arm2world

    f = w.camera.capture("left")
    gt = f.ground_truth
    ids = [k for k, v in gt.names.items() if v == name] if gt else []
    k = f.intrinsics
    out["rgb"].append(f.rgb)
    out["depth"].append(f.depth.astype(np.float32))
    out["cam2base"].append(w.arm.flange_pose() @ f.cam2flange)
    out["arm2world"].append(arm2world(w.base.pose(), rc))
    out["K"].append([k.fx, k.fy, k.cx, k.cy, k.width, k.height])
    out["item"].append(name)
    out["gt"].append(gt.instance_ids if gt else np.zeros(f.depth.shape, np.int32))
    out["gt_target"].append(ids[0] if ids else -1)


def load_frames(seed: int, cache: Path | None = None) -> dict[str, np.ndarray]:
    path = cache_dir(cache) / f"frames-v{CACHE_VERSION}-seed{seed}.npz"
    if not path.is_file():
        import multiprocessing as mp

        try:
            import mujoco  # noqa: F401
        except ImportError as exc:
            raise InputError(
                "lightgrasp perf renders its frames with the sim extra "
                "(pip install 'lightgrasp[sim]')"
            ) from exc
        proc = mp.get_context("spawn").Process(target=render_frames, args=(path, seed))
        proc.start()
        proc.join()
        if proc.exitcode != 0 or not path.is_file():
            raise InputError(f"rendering the perf frames failed (exit {proc.exitcode})")
    with np.load(path, allow_pickle=False) as data:
        return {k: data[k] for k in data.files}


def frames_from(data: dict[str, Any]) -> list[dict[str, Any]]:
    """The cached arrays as one dict per frame, with its intrinsics as a value. Without
    ``far_index`` / ``arm2world`` (frames from elsewhere) every frame is a far view."""
    from lightgrasp.geometry import CameraIntrinsics

    frames = []
    n = len(data["item"])
    far_index = data.get("far_index", np.full(n, -1))
    for i in range(n):
        fx, fy, cx, cy, w, h = data["K"][i]
        K = CameraIntrinsics(fx=fx, fy=fy, cx=cx, cy=cy, width=int(w), height=int(h))
        keys = ("rgb", "depth", "cam2base", "gt", "gt_target")
        frames.append(
            {k: data[k][i] for k in keys}
            | {"K": K, "item": str(data["item"][i]), "far_index": int(far_index[i])}
            | ({"arm2world": data["arm2world"][i]} if "arm2world" in data else {})
        )
    return frames


def far_estimates(
    pipe: Any, frames: list[dict[str, Any]], robot: Any, far_confidence: float, space: Any = None
) -> int:
    """Set ``frame["far_P_base"]`` on every near view: its item's 3-D points in its
    level's far view (the pipeline's mask at ``far_confidence``, detected in the board's
    ``space`` when given as the task does, else the ground truth's), carried through the
    base motion into the near view's arm base frame, as the task's near detection gets
    them (``perf`` projects them into the near image, timed). Returns how many far views
    needed the ground truth."""
    from lightgrasp.geometry import invert, transform_points
    from lightgrasp.perception import estimate_pose, object_points
    from lightgrasp.perception.far_crop import project_space

    lo, hi = robot.camera.depth_range_m
    stand_ins = 0
    for fr in frames:
        if fr["far_index"] < 0 or "arm2world" not in fr:
            continue
        far = frames[fr["far_index"]]
        search = None
        if space is not None:
            world2cam = invert(far["cam2base"]) @ invert(far["arm2world"])
            search = project_space(space.lo, space.hi, world2cam, far["K"])
        res = pipe.run(far["rgb"], fr["item"], depth=far["depth"], confidence=far_confidence,
                       search_box=search)  # fmt: skip
        mask = res.mask
        if mask is None:
            mask, stand_ins = far["gt"] == fr["gt_target"], stand_ins + 1
        if not mask.any():
            continue
        pose = estimate_pose(mask)
        pts = object_points(
            pose, far["depth"], far["K"], far["cam2base"], min_depth=lo, max_depth=hi
        )
        if not len(pts):
            continue
        far2near = invert(fr["arm2world"]) @ far["arm2world"]
        fr["far_P_base"] = transform_points(far2near, pts.P_base)
    return stand_ins
