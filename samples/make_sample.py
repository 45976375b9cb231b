"""Write the sample shelf frame used by the README quick start and the CLI tests.

A ray-cast (exact) 672 x 376 view of four items on a shelf board, seen by the
eye-in-hand left camera 0.38 m from the soup can with the tool level and the camera
pitched 25 degrees down (the task's near view):

- can: a soup can standing upright (66 x 122 mm): front grasp at the centroid;
- jug: a 100 mm wide jug with a 40 mm neck: too wide at the centroid, so the
  width-aware search moves up to the neck;
- soap: a soap bar lying at 30 degrees: grasped from above across its 60 mm side;
- a box standing beside the can (not a target).

Files (in this directory): shelf_rgb.png, shelf_depth.npy (float32 metres, NaN where
nothing is seen), shelf_camera.json (intrinsics + cam2base UR pose),
shelf_<item>_mask.png and shelf_<item>_obstacles.png (0 / 255). Run:
``python samples/make_sample.py`` (deterministic; rewrites the files).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import cv2
import numpy as np

from lightgrasp.geometry import matrix_to_pose
from lightgrasp.perception.synthetic import SHELF_TOP_Z, Box, Cylinder, shelf_scene

Z0 = SHELF_TOP_Z
ITEMS = {  # label: (name, shapes)
    1: ("can", [Cylinder((0.55, 0.0, Z0 + 0.061), 0.033, 0.122)]),
    2: (
        "jug",
        [
            Box((0.56, -0.15, Z0 + 0.06), (0.07, 0.10, 0.12)),
            Cylinder((0.56, -0.15, Z0 + 0.155), 0.02, 0.07),
        ],
    ),
    3: ("soap", [Box((0.47, 0.12, Z0 + 0.015), (0.06, 0.09, 0.03), yaw_deg=30.0)]),
    4: ("box", [Box((0.58, 0.11, Z0 + 0.08), (0.05, 0.07, 0.16))]),
}
TARGETS = ("can", "jug", "soap")
COLOURS = {
    0: (196, 170, 130),
    1: (200, 40, 40),
    2: (230, 230, 235),
    3: (120, 200, 120),
    4: (240, 190, 60),
}  # RGB


def write_sample(out: Path) -> list[Path]:
    """Render the frame and write the files; returns their paths."""
    shapes = [(label, s) for label, (_, parts) in ITEMS.items() for s in parts]
    scene = shelf_scene(shapes, target=(0.55, 0.0, Z0 + 0.061), distance=0.38)
    out.mkdir(parents=True, exist_ok=True)
    written = []

    def save_png(name: str, img: np.ndarray) -> None:
        path = out / name
        if not cv2.imwrite(str(path), img):
            raise OSError(f"cannot write {path}")
        written.append(path)

    save_png("shelf_rgb.png", cv2.cvtColor(scene.rgb(COLOURS), cv2.COLOR_RGB2BGR))
    np.save(out / "shelf_depth.npy", scene.depth.astype(np.float32))
    written.append(out / "shelf_depth.npy")
    k = scene.intrinsics
    camera = {
        "intrinsics": {
            "fx": k.fx,
            "fy": k.fy,
            "cx": k.cx,
            "cy": k.cy,
            "width": k.width,
            "height": k.height,
        },
        "cam2base_pose": [round(float(v), 9) for v in matrix_to_pose(scene.cam2base)],
        "note": "cam2base: OpenCV optical frame -> arm base frame (UR pose, m + rotvec)",
    }
    (out / "shelf_camera.json").write_text(json.dumps(camera, indent=2) + "\n")
    written.append(out / "shelf_camera.json")
    for label, (name, _) in ITEMS.items():
        if name not in TARGETS:
            continue
        mask = scene.labels == label
        others = (scene.labels >= 1) & ~mask
        save_png(f"shelf_{name}_mask.png", mask.astype(np.uint8) * 255)
        save_png(f"shelf_{name}_obstacles.png", others.astype(np.uint8) * 255)
    return written


def main() -> int:
    here = Path(__file__).resolve().parent
    for path in write_sample(here):
        print(path.relative_to(here.parent))
    k = json.loads((here / "shelf_camera.json").read_text())
    intr = ",".join(f"{k['intrinsics'][c]:.6g}" for c in ("fx", "fy", "cx", "cy"))
    pose = ",".join(f"{v:.6g}" for v in k["cam2base_pose"])
    print(
        f"\nlightgrasp pose --mask samples/shelf_can_mask.png --image samples/shelf_rgb.png "
        f"--depth samples/shelf_depth.npy --intrinsics {intr} --camera-pose {pose}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
