"""``lightgrasp detect``: detection, mask, pose and grasp on one frame with the ONNX models.

Reads an RGB image (PNG / JPEG), optionally planar depth (.npy, metres or integer mm) and
the camera (JSON as for ``lightgrasp pose``), runs the perception pipeline for ``--item``,
then the paper's pose estimation and, with depth and camera, the width-aware grasp.
``--stages DIR`` writes the paper's figures 2-6 as images: 2 detections, 3 the prompted
mask, 4 the binary contour image, 5 PCA + min-area rectangle + gripper boxes, 6 the
final grasp point. Exit status: 0 found (and grasped), 1 not detected / mask rejected /
no feasible grasp, 2 bad input or missing model files.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np

from lightgrasp.errors import InputError, NoGraspError

EPILOG = """\
models (in --models, default $LIGHTGRASP_MODELS or models/), by pipeline:
{models}
example:
  lightgrasp detect frame.png --depth depth.npy --camera camera.json \\
      --item tomato_soup_can --stages out/stages --annotate out/grasp.png
exit status: 0 found, 1 not detected / mask rejected / no grasp, 2 bad input."""

BOX_COLOURS = ((0, 200, 255), (255, 128, 0), (0, 255, 0), (255, 0, 255), (0, 128, 255))


def register(subparsers: Any) -> None:
    from lightgrasp.pipelines import DEFAULT_PIPELINE, PIPELINES, PRECISION_MODES

    models = "\n".join(
        f"  {s.name}: " + ", ".join(f"{r.role} {' or '.join(r.files)}" for r in s.roles)
        for s in PIPELINES.values()
    )
    p = subparsers.add_parser(
        "detect",
        help="detect, segment, estimate the pose and plan the grasp on one image",
        description="Run the perception pipeline (ONNX models, onnxruntime) for one item "
        "on one frame: detection, box-prompted mask, PCA pose and, with depth and the "
        "camera, the grasp command [X, Y, Z, rx, ry, rz].",
        epilog=EPILOG.format(models=models),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("image", help="RGB image (PNG / JPEG)")
    p.add_argument("--item", required=True, help="class name of the item to find")
    p.add_argument("--depth", help="planar depth .npy, same size as the image")
    p.add_argument("--camera", help="camera JSON (intrinsics + cam2base_pose)")
    p.add_argument("--intrinsics", help="fx,fy,cx,cy in pixels (overrides --camera)")
    p.add_argument("--camera-pose", help="cam2base UR pose x,y,z,rx,ry,rz (m, rad)")
    p.add_argument(
        "--pipeline",
        choices=PIPELINES,
        default=DEFAULT_PIPELINE,
        help=f"a registered pipeline (default {DEFAULT_PIPELINE}; docs/perception.md)",
    )
    p.add_argument("--models", type=Path, help="directory of the ONNX models")
    p.add_argument(
        "--precision", choices=PRECISION_MODES, default="fp32",
        help="model files: fp32, int8 (`lightgrasp quantize`; docs/perception.md) or auto "
        "(each model's faster file here, timed once) (default fp32)",
    )  # fmt: skip
    p.add_argument("--threads", type=int, default=2, help="onnxruntime threads (default 2)")
    p.add_argument("--confidence", type=float, default=0.7, help="detector threshold (0.7)")
    p.add_argument(
        "--segmenter-confidence", type=float, default=0.6, help="segmenter threshold (0.6)"
    )
    p.add_argument("--robot-config", help="robot YAML (gripper and depth range)")
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    p.add_argument("--annotate", metavar="OUT.png", help="write the annotated image here")
    p.add_argument("--stages", metavar="DIR", type=Path, help="write figures 2-6 here")
    p.set_defaults(func=run)


def _read_rgb(path: str) -> np.ndarray:
    import cv2

    if not Path(path).is_file():
        raise InputError(f"image file not found: {path}")
    bgr = cv2.imread(path, cv2.IMREAD_COLOR)
    if bgr is None:
        raise InputError(f"cannot read image: {path}")
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def _draw_detections(bgr: np.ndarray, res: Any) -> np.ndarray:
    import cv2

    out = bgr.copy()
    d = res.detections
    for i, (box, conf, name) in enumerate(zip(d.xyxy, d.confidence, d.names, strict=True)):
        col = (0, 0, 255) if i == res.target else BOX_COLOURS[int(d.class_id[i]) % 5]
        x1, y1, x2, y2 = (int(round(float(v))) for v in box)
        cv2.rectangle(out, (x1, y1), (x2 - 1, y2 - 1), col, 2 if i == res.target else 1)
        label = f"{name} {conf:.2f}"
        (tw, th), _ = cv2.getTextSize(label, cv2.FONT_HERSHEY_SIMPLEX, 0.4, 1)
        y0 = max(y1, th + 3)
        cv2.rectangle(out, (x1, y0 - th - 3), (x1 + tw + 2, y0), col, -1)
        cv2.putText(out, label, (x1 + 1, y0 - 2), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 1)
    return out


def _draw_mask(bgr: np.ndarray, res: Any) -> np.ndarray:
    import cv2

    out = bgr.copy()
    if res.obstacles.any():
        out[res.obstacles] = (0.6 * out[res.obstacles] + (0, 0, 100)).astype(np.uint8)
    if res.mask is not None:
        out[res.mask] = (0.4 * out[res.mask] + (0, 150, 0)).astype(np.uint8)
    if res.region is not None:
        x1, y1, x2, y2 = res.region
        cv2.rectangle(out, (x1, y1), (x2 - 1, y2 - 1), (200, 200, 200), 1)
    if res.box is not None:
        x1, y1, x2, y2 = (int(round(v)) for v in res.box)
        cv2.rectangle(out, (x1, y1), (x2 - 1, y2 - 1), (0, 0, 255), 1)
    return out


def _write(path: Path, image: np.ndarray) -> str:
    from lightgrasp.cli.pose import _write_annotation

    _write_annotation(str(path), image)
    return str(path)


def _stages(out_dir: Path, bgr: np.ndarray, res: Any, pose: Any, grasp: Any) -> list[str]:
    import cv2

    from lightgrasp.perception import draw_pose

    out_dir.mkdir(parents=True, exist_ok=True)
    files = [_write(out_dir / "fig2_detections.png", _draw_detections(bgr, res))]
    files.append(_write(out_dir / "fig3_mask.png", _draw_mask(bgr, res)))
    if pose is None:
        return files
    binary = np.zeros(bgr.shape[:2], np.uint8)
    cv2.drawContours(binary, [pose.contour.reshape(-1, 1, 2)], -1, 255, thickness=cv2.FILLED)
    files.append(_write(out_dir / "fig4_contour.png", binary))
    files.append(_write(out_dir / "fig5_pca.png", draw_pose(binary, pose, grasp=grasp)))
    final = draw_pose(bgr, pose, grasp=grasp)
    if grasp is not None:
        text = "grasp " + " ".join(f"{v:+.3f}" for v in grasp.command)
        cv2.putText(final, text, (6, bgr.shape[0] - 8), cv2.FONT_HERSHEY_SIMPLEX, 0.42,
                    (255, 255, 255), 1, cv2.LINE_AA)  # fmt: skip
    files.append(_write(out_dir / "fig6_grasp.png", final))
    return files


def _result_dict(res: Any, args: argparse.Namespace) -> dict[str, Any]:
    d = res.detections
    return {
        "item": args.item,
        "pipeline": args.pipeline,
        "detections": [
            {"class": n, "confidence": round(float(c), 4), "box_xyxy": np.round(b, 1).tolist()}
            for n, c, b in zip(d.names, d.confidence, d.xyxy, strict=True)
        ],
        "target": res.target,
        "confidence": round(res.confidence, 4),
        "box_xyxy": None if res.box is None else [round(v, 1) for v in res.box],
        "mask_method": res.method,
        "zoomed": bool(res.zoomed),
        "mask_pixels": None if res.mask is None else int(res.mask.sum()),
        "mask_check": None if res.check is None else {
            k: round(float(v), 4) for k, v in vars(res.check).items()
        },
        "rejected": res.rejected,
        "timings_ms": {k: round(v * 1000.0, 2) for k, v in res.timings_s.items()},
    }  # fmt: skip


def _text(r: dict[str, Any]) -> str:
    from lightgrasp.cli.pose import _text as pose_text

    lines = [f"{len(r['detections'])} detections ({r['pipeline']}):"]
    lines += [f"  {d['class']} {d['confidence']:.2f} {d['box_xyxy']}" for d in r["detections"]]
    if r["target"] is None:
        lines.append(f"{r['item']}: not detected")
    elif r["rejected"]:
        lines.append(f"{r['item']}: mask rejected: {r['rejected']}")
    else:
        lines.append(
            f"{r['item']}: confidence {r['confidence']:.2f}, mask {r['mask_pixels']} px "
            f"({r['mask_method']})"
        )
    lines.append("timings: " + ", ".join(f"{k} {v:.1f} ms" for k, v in r["timings_ms"].items()))
    if r.get("pose"):
        lines.append(pose_text(r))
    lines += [f"stage image: {f}" for f in r.get("stages", [])]
    return "\n".join(lines)


def _check_numbers(args: argparse.Namespace) -> None:
    """--threads at least 1, the confidences in [0, 1]."""
    if args.threads < 1:
        raise InputError(f"--threads must be >= 1, got {args.threads}")
    for flag, v in (
        ("--confidence", args.confidence),
        ("--segmenter-confidence", args.segmenter_confidence),
    ):
        if not 0.0 <= v <= 1.0:
            raise InputError(f"{flag} must be in [0, 1], got {v}")


def run(args: argparse.Namespace) -> int:
    import cv2

    from lightgrasp.cli.pose import grasp_dict, pose_dict, read_camera, read_depth_file
    from lightgrasp.config import load_robot_config
    from lightgrasp.perception import draw_pose, estimate_pose, plan_grasp
    from lightgrasp.perception.pipeline import PerceptionPipeline, PipelineConfig

    rgb = _read_rgb(args.image)
    shape = (int(rgb.shape[0]), int(rgb.shape[1]))
    depth = read_depth_file(args.depth, shape) if args.depth else None
    has_camera = bool(args.camera or args.intrinsics or args.camera_pose)
    if has_camera and depth is None:
        raise InputError("--camera / --intrinsics / --camera-pose need --depth")
    intr = cam2base = None
    if depth is not None and has_camera:
        intr, cam2base = read_camera(args, shape)
    _check_numbers(args)
    robot = load_robot_config(args.robot_config)
    lo, hi = robot.camera.depth_range_m
    cfg = PipelineConfig(
        pipeline=args.pipeline, models_dir=args.models, threads=args.threads,
        precision=args.precision, detector_confidence=args.confidence,
        segmenter_confidence=args.segmenter_confidence,
        min_depth=lo, max_depth=hi,
    )  # fmt: skip
    pipe = PerceptionPipeline.from_config(cfg)
    res = pipe.run(rgb, args.item, depth=depth)
    result = _result_dict(res, args)
    code = 1 if res.mask is None else 0
    pose = grasp = None
    if res.mask is not None:
        pose = estimate_pose(res.mask)
        result["pose"] = pose_dict(pose)
        if depth is not None and intr is not None and cam2base is not None:
            try:
                grasp = plan_grasp(
                    res.mask, depth, intr, cam2base, gripper=robot.gripper,
                    obstacles=res.obstacles, pose2d=pose, min_depth=lo, max_depth=hi,
                    box_xyxy=None if res.target is None else res.detections.xyxy[res.target],
                )  # fmt: skip
                result["grasp"] = grasp_dict(grasp)
            except NoGraspError as exc:
                result["no_grasp"] = exc.reason
                code = 1
    bgr = cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)
    if args.stages:
        result["stages"] = _stages(args.stages, bgr, res, pose, grasp)
    if args.annotate:
        img = draw_pose(bgr, pose, grasp=grasp, intrinsics=intr, cam2base=cam2base) if pose else (
            _draw_mask(_draw_detections(bgr, res), res)
        )  # fmt: skip
        result["annotated"] = _write(Path(args.annotate), img)
    print(json.dumps(result, indent=2) if args.json else _text(result))
    return code
