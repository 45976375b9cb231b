"""Write the simulator sample frames (run once; outputs are committed).

    python samples/make_sim_sample.py

Takes two of the frames ``lightgrasp perf`` renders (scene seed 0, level 1): the far
view from the start pose and the aligned near view of the sparkling can, and writes, per
view, ``sim_<view>_rgb.png``, ``sim_<view>_depth.npy`` (float32 metres, NaN invalid)
and ``sim_<view>_camera.json`` (intrinsics + cam2base, the format ``lightgrasp detect
--camera`` reads) and ``sim_<view>_<item>_mask.png`` (the item's true mask from the
segmentation render, 255 = item). These are what the trained models see in the benchmark, unlike
``shelf_rgb.png`` (a hand-built scene of plain shapes for the geometry commands).
"""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np

from lightgrasp.cli.perf import load_frames
from lightgrasp.geometry import matrix_to_pose

HERE = Path(__file__).resolve().parent


def main() -> None:
    fr = load_frames(0)
    picks = {"far": 0, "near": 2}  # the far view (first item) and the sparkling can near
    for view, i in picks.items():
        cv2.imwrite(str(HERE / f"sim_{view}_rgb.png"), cv2.cvtColor(fr["rgb"][i], cv2.COLOR_RGB2BGR))
        np.save(HERE / f"sim_{view}_depth.npy", fr["depth"][i].astype(np.float32))
        fx, fy, cx, cy, w, h = (float(v) for v in fr["K"][i])
        cam = {
            "intrinsics": {"fx": fx, "fy": fy, "cx": cx, "cy": cy, "width": int(w), "height": int(h)},
            "cam2base_pose": [round(float(v), 9) for v in matrix_to_pose(fr["cam2base"][i])],
            "note": f"level 1, scene seed 0, {view} view (item {fr['item'][i]}); cam2base: "
            "OpenCV optical frame -> arm base frame (UR pose, m + rotvec)",
        }
        (HERE / f"sim_{view}_camera.json").write_text(json.dumps(cam, indent=2) + "\n")
        gt = (fr["gt"][i] == fr["gt_target"][i]).astype(np.uint8) * 255
        cv2.imwrite(str(HERE / f"sim_{view}_{fr['item'][i]}_mask.png"), gt)
        print(f"wrote sim_{view}_* ({fr['item'][i]})")


if __name__ == "__main__":
    main()
