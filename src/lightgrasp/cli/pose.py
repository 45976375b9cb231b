"""``lightgrasp pose``: the paper's pose estimation (and grasp) for one mask.

Reads a binary mask PNG (optionally the RGB image, a planar depth ``.npy`` in metres and
the camera), prints the PCA pose and, when depth is given, the posture and the planned
grasp with its UR command; ``--annotate`` writes the figure 5 / 6 annotation.
Exit codes: 0 grasp (or pose) found, 1 no feasible grasp, 2 bad input.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from lightgrasp.errors import DepthError, InputError, NoGraspError

EPILOG = """\
camera: --intrinsics fx,fy,cx,cy (pixels) and --camera-pose x,y,z,rx,ry,rz (the
camera's optical frame in the arm base frame as a UR pose: metres + rotation vector),
or --camera FILE.json with {"intrinsics": {"fx", "fy", "cx", "cy"}, "cam2base_pose":
[x, y, z, rx, ry, rz]}; the flags override the file. Depth: float metres (NaN invalid)
or integer millimetres. Example (samples/make_sample.py writes these files):
  lightgrasp pose --mask samples/shelf_can_mask.png --image samples/shelf_rgb.png \\
      --depth samples/shelf_depth.npy --camera samples/shelf_camera.json \\
      --obstacles samples/shelf_can_obstacles.png --annotate out/can.png
exit status: 0 pose (and grasp) found, 1 no feasible grasp, 2 bad input."""


def register(subparsers: Any) -> None:
    """Add the ``pose`` command (see :mod:`lightgrasp.cli.main`)."""
    p = subparsers.add_parser(
        "pose",
        help="PCA pose, posture and width-aware grasp of one object mask",
        description="Estimate an object's 2-D pose from its binary mask (contour, PCA, "
        "enhanced point, min-area rectangle) and, with depth and the camera pose, its "
        "posture and a grasp with the robot command [X, Y, Z, rx, ry, rz].",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--mask", required=True, help="binary mask PNG (0 / non-zero)")
    p.add_argument("--image", help="RGB image (PNG / JPEG) to annotate")
    p.add_argument("--depth", help="planar depth .npy, same size as the mask")
    p.add_argument("--intrinsics", help="fx,fy,cx,cy in pixels")
    p.add_argument("--camera-pose", help="cam2base UR pose x,y,z,rx,ry,rz (m, rad)")
    p.add_argument("--camera", help="camera JSON (intrinsics + cam2base_pose)")
    p.add_argument("--obstacles", help="mask PNG of the neighbouring objects")
    p.add_argument("--posture", choices=("auto", "upright", "lying"), default="auto")
    p.add_argument("--posture-method", choices=("depth", "paper"), default="depth")
    p.add_argument(
        "--enhanced-distance", type=float, default=20.0, help="enhanced point offset (px)"
    )
    p.add_argument("--robot-config", help="robot YAML (gripper and depth range)")
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    p.add_argument("--annotate", metavar="OUT.png", help="write the annotated image here")
    p.set_defaults(func=run)


def _existing(path: str, what: str) -> Path:
    p = Path(path)
    if not p.is_file():
        raise InputError(f"{what} file not found: {path}")
    return p


def read_mask(path: str, what: str = "mask") -> np.ndarray:
    """A mask image as (H, W); colour images must have equal channels."""
    import cv2

    img = cv2.imread(str(_existing(path, what)), cv2.IMREAD_UNCHANGED)
    if img is None:
        raise InputError(f"cannot read {what} image: {path}")
    if img.ndim == 3:
        if img.shape[2] == 4:
            img = img[:, :, :3]
        if not (
            np.array_equal(img[:, :, 0], img[:, :, 1])
            and np.array_equal(img[:, :, 0], img[:, :, 2])
        ):
            raise InputError(f"{what} {path} must be single-channel (got a colour image)")
        img = img[:, :, 0]
    return img


def read_image(path: str, shape: tuple[int, int]) -> np.ndarray:
    import cv2

    img = cv2.imread(str(_existing(path, "image")), cv2.IMREAD_COLOR)
    if img is None:
        raise InputError(f"cannot read image: {path}")
    if img.shape[:2] != shape:
        raise InputError(
            f"image {path} is {img.shape[1]}x{img.shape[0]}, mask is {shape[1]}x{shape[0]}"
        )
    return img


def read_depth_file(path: str, shape: tuple[int, int]) -> np.ndarray:
    try:
        d = np.load(_existing(path, "depth"), allow_pickle=False)
    except (ValueError, OSError, EOFError) as exc:
        raise InputError(f"cannot read depth {path}: {exc}") from exc
    if not isinstance(d, np.ndarray) or d.ndim != 2:
        raise InputError(f"depth {path} must hold one 2-D array")
    if d.shape != shape:
        raise InputError(f"depth {path} has shape {d.shape}, mask has {shape}")
    if np.issubdtype(d.dtype, np.integer):
        return d.astype(float) / 1000.0  # millimetres
    if not np.issubdtype(d.dtype, np.floating):
        raise InputError(f"depth {path} has dtype {d.dtype}; expected float metres or int mm")
    return d.astype(float)


def parse_numbers(text: str, n: int, what: str) -> np.ndarray:
    try:
        vals = np.array([float(v) for v in text.replace(" ", "").split(",")])
    except ValueError as exc:
        raise InputError(f"{what} must be {n} comma-separated numbers, got {text!r}") from exc
    if vals.size != n or not np.all(np.isfinite(vals)):
        raise InputError(f"{what} must be {n} finite comma-separated numbers, got {text!r}")
    return vals


def read_camera(args: argparse.Namespace, shape: tuple[int, int]) -> tuple[Any, np.ndarray]:
    """Intrinsics and cam2base from --camera and/or --intrinsics / --camera-pose."""
    from lightgrasp.geometry import CameraIntrinsics, check_transform, pose_to_matrix

    k: np.ndarray | None = None
    pose: np.ndarray | None = None
    if args.camera:
        try:
            data = json.loads(_existing(args.camera, "camera").read_text())
            ki = data["intrinsics"]
            k = np.array([float(ki[key]) for key in ("fx", "fy", "cx", "cy")])
            if "cam2base_pose" in data:
                pose = np.asarray(data["cam2base_pose"], dtype=float).reshape(6)
            else:
                cam2base = check_transform(np.asarray(data["cam2base"], dtype=float))
                from lightgrasp.geometry import matrix_to_pose

                pose = matrix_to_pose(cam2base)
        except (json.JSONDecodeError, KeyError, TypeError, ValueError) as exc:
            raise InputError(f"camera file {args.camera} is not valid: {exc}") from exc
    if args.intrinsics:
        k = parse_numbers(args.intrinsics, 4, "--intrinsics")
    if args.camera_pose:
        pose = parse_numbers(args.camera_pose, 6, "--camera-pose")
    if k is None or pose is None:
        raise InputError("--depth needs --intrinsics and --camera-pose (or --camera)")
    intr = CameraIntrinsics(fx=k[0], fy=k[1], cx=k[2], cy=k[3], width=shape[1], height=shape[0])
    return intr, pose_to_matrix(pose)


def _r(v: Any, nd: int = 4) -> Any:
    return np.round(np.asarray(v, dtype=float), nd).tolist()


def pose_dict(pose: Any) -> dict[str, Any]:
    (cx, cy), (w, h), a = pose.min_area_rect
    return {
        "centroid_px": _r(pose.centroid, 2),
        "angle_deg": round(pose.angle_deg, 3),
        "primary_axis": _r(pose.primary_axis),
        "secondary_axis": _r(pose.secondary_axis),
        "eigenvalues": _r(pose.eigenvalues, 2),
        "enhanced_point_px": _r(pose.enhanced_point, 2),
        "min_area_rect": {
            "center_px": _r((cx, cy), 2),
            "size_px": _r((w, h), 2),
            "angle_deg": round(a, 3),
        },
        "area_px": pose.area_px,
        "n_blobs": pose.n_blobs,
        "notes": list(pose.notes),
    }


def grasp_dict(g: Any) -> dict[str, Any]:
    return {
        "strategy": g.strategy,
        "posture": g.posture,
        "command": _r(g.command, 5),
        "pregrasp_command": _r(g.pregrasp_command, 5),
        "tcp2base": _r(g.tcp2base, 6),
        "object_width_m": round(g.object_width_m, 4),
        "opening_width_m": round(g.opening_width_m, 4),
        "approach": _r(g.approach),
        "closing": _r(g.closing),
        "grasp_pixel": _r(g.grasp_pixel, 1),
        "P_grasp_base": _r(g.P_grasp_base, 4),
        "roll_2d_deg": round(g.roll_2d_deg, 2),
        "roll_3d_deg": None if g.roll_3d_deg is None else round(g.roll_3d_deg, 2),
        "roll_deg": round(g.roll_deg, 2),
        "roll_source": g.roll_source,
        "rejected": list(g.rejected),
        "notes": list(g.notes),
    }


def _text(result: dict[str, Any]) -> str:
    p = result["pose"]
    r = p["min_area_rect"]
    lines = [
        f"pose: centroid ({p['centroid_px'][0]:.1f}, {p['centroid_px'][1]:.1f}) px, "
        f"angle {p['angle_deg']:+.2f} deg, enhanced point ({p['enhanced_point_px'][0]:.1f}, "
        f"{p['enhanced_point_px'][1]:.1f}) px",
        f"  eigenvalues {p['eigenvalues']} px^2, area {p['area_px']} px, min-area rect "
        f"{r['size_px'][0]:.1f} x {r['size_px'][1]:.1f} px at {r['angle_deg']:+.2f} deg",
    ]
    lines += [f"  note: {n}" for n in p["notes"]]
    post = result.get("posture")
    if post:
        lines.append(
            f"posture: {post['posture']} ({post['method']} rule: vertical "
            f"{post['vertical_m']:.3f} m, horizontal {post['horizontal_m']:.3f} m, "
            f"threshold {post['threshold']})"
        )
    g = result.get("grasp")
    if g:
        lines += [
            f"grasp: {g['strategy']} ({g['posture']}), object width "
            f"{g['object_width_m'] * 1000:.1f} mm, open to {g['opening_width_m'] * 1000:.1f} mm",
            f"  command [X, Y, Z, rx, ry, rz] = {g['command']}",
            f"  pre-grasp                    = {g['pregrasp_command']}",
            f"  approach {g['approach']}, closing {g['closing']}",
            f"  roll {g['roll_deg']:+.1f} deg ({g['roll_source']}; 2-D PCA "
            f"{g['roll_2d_deg']:+.1f}, 3-D "
            + ("n/a" if g["roll_3d_deg"] is None else f"{g['roll_3d_deg']:+.1f}")
            + ")",
        ]
        lines += [f"  rejected: {x}" for x in g["rejected"]]
        lines += [f"  note: {n}" for n in g["notes"]]
    if result.get("no_grasp"):
        lines.append(f"grasp: none: {result['no_grasp']}")
    if result.get("annotated"):
        lines.append(f"annotated image: {result['annotated']}")
    return "\n".join(lines)


def _write_annotation(path: str, image: np.ndarray) -> None:
    import cv2

    from lightgrasp.io import atomic_write_bytes

    ext = Path(path).suffix.lower() or ".png"
    if ext not in (".png", ".jpg", ".jpeg", ".bmp"):
        raise InputError(f"--annotate must end in .png, .jpg or .bmp, got {path}")
    ok, buf = cv2.imencode(ext, image)
    if not ok:
        raise InputError(f"cannot encode the annotated image as {ext}")
    atomic_write_bytes(path, buf.tobytes())


def run(args: argparse.Namespace) -> int:
    from lightgrasp.perception import draw_pose, estimate_pose

    mask = read_mask(args.mask)
    shape = (int(mask.shape[0]), int(mask.shape[1]))
    image = read_image(args.image, shape) if args.image else None
    if not np.isfinite(args.enhanced_distance) or args.enhanced_distance < 0:
        raise InputError(f"--enhanced-distance must be >= 0, got {args.enhanced_distance}")
    if (args.intrinsics or args.camera_pose or args.obstacles) and not args.depth:
        raise InputError("--intrinsics / --camera-pose / --obstacles need --depth")
    pose = estimate_pose(mask, enhanced_distance_px=args.enhanced_distance)
    result: dict[str, Any] = {"pose": pose_dict(pose), "posture": None, "grasp": None}
    grasp = None
    intr = cam2base = None
    code = 0
    if args.depth:
        depth = read_depth_file(args.depth, shape)
        intr, cam2base = read_camera(args, shape)
        grasp, code = _posture_and_grasp(args, mask, depth, intr, cam2base, pose, result)
    if args.annotate:
        canvas = image if image is not None else np.where(mask > 0, 110, 30).astype(np.uint8)
        out = draw_pose(canvas, pose, grasp=grasp, intrinsics=intr, cam2base=cam2base)
        _write_annotation(args.annotate, out)
        result["annotated"] = args.annotate
    print(json.dumps(result, indent=2) if args.json else _text(result))
    return code


def _posture_and_grasp(
    args: argparse.Namespace,
    mask: np.ndarray,
    depth: np.ndarray,
    intr: Any,
    cam2base: np.ndarray,
    pose: Any,
    result: dict[str, Any],
) -> tuple[Any, int]:
    """Classify the posture (unless given) and plan the grasp, filling ``result``.

    Returns the grasp (None when none fits) and the exit code (1 for no grasp).
    """
    from lightgrasp.config import load_robot_config
    from lightgrasp.perception import classify_posture, plan_grasp

    obstacles = read_mask(args.obstacles, "obstacles") if args.obstacles else None
    if obstacles is not None and obstacles.shape != mask.shape:
        raise InputError(f"obstacles {args.obstacles} size differs from the mask's")
    robot = load_robot_config(args.robot_config)
    lo, hi = robot.camera.depth_range_m
    posture = None if args.posture == "auto" else args.posture
    try:
        if posture is None:
            pr = classify_posture(
                mask,
                depth,
                intr,
                cam2base,
                method=args.posture_method,
                pose2d=pose,
                min_depth=lo,
                max_depth=hi,
            )
            posture = pr.posture
            result["posture"] = {
                "posture": pr.posture,
                "method": pr.method,
                "vertical_m": round(pr.vertical_m, 4),
                "horizontal_m": round(pr.horizontal_m, 4),
                "threshold": pr.threshold,
                "notes": list(pr.notes),
            }
        grasp = plan_grasp(
            mask,
            depth,
            intr,
            cam2base,
            gripper=robot.gripper,
            obstacles=obstacles,
            posture=posture,
            pose2d=pose,
            min_depth=lo,
            max_depth=hi,
        )
    except NoGraspError as exc:
        result["no_grasp"] = exc.reason
        return None, 1
    except DepthError as exc:
        raise DepthError(f"{exc} (depth file {args.depth})") from exc
    result["grasp"] = grasp_dict(grasp)
    return grasp, 0
