"""The on-disk dataset: one shared image folder, three Ultralytics label sets.

    DIR/
      images/<split>/<split>_<index>.png       the rendered frames (shared)
      instances/<split>/<stem>.png             uint8 instance map: j = label line j
                                               (1-based), 255 = unlabelled object
      meta/<split>/<stem>.json                 seed, view, items, draws (written last:
                                               a frame with its meta file is complete)
      depth/<split>/<stem>.npy                 float16 metres, NaN invalid (--save-depth)
      det/        images/<split>/<stem>.png -> ../../../images/<split>/<stem>.png
                  labels/<split>/<stem>.txt, data.yaml
                  (detector: the 16 catalogue classes, "class cx cy w h")
      seg/        images/... (links), labels/..., data.yaml
                  (class-agnostic segmenter: one class "object", polygons)
      seg-items/  images/... (links), labels/..., data.yaml
                  (one-stage segmenter: the 16 classes, polygons)
      det-objects/ images/... (links), labels/..., data.yaml
                  (class-agnostic detector: one class "object", boxes)
      dataset.json                             generator config, counts, timings
      contact_sheet.png

Ultralytics finds a label by replacing the last ``/images/`` of the image path with
``/labels/``, and it resolves the split folder of ``data.yaml`` (a symlinked folder would
lead it back to the shared ``images/``). Each task root therefore holds one relative
symlink per image: no copies, and the tree can be moved or copied with ``cp -a`` /
``rsync -a``.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from lightgrasp.data.labels import detection_line, segmentation_line
from lightgrasp.data.seeds import SPLITS, frame_stem
from lightgrasp.errors import InputError
from lightgrasp.io import atomic_write_bytes, atomic_write_text

if TYPE_CHECKING:
    from lightgrasp.data.render import FrameSample

TASKS: tuple[str, ...] = ("det", "seg", "seg-items", "det-objects")
"""Label sets: detector (16 classes), class-agnostic segmenter, one-stage segmenter,
class-agnostic detector (every labelled object is class 0 ``object``)."""
AGNOSTIC_TASKS = ("seg", "det-objects")


def image_path(root: Path, split: str, index: int, fmt: str) -> Path:
    return root / "images" / split / f"{frame_stem(split, index)}.{fmt}"


def meta_path(root: Path, split: str, index: int) -> Path:
    return root / "meta" / split / f"{frame_stem(split, index)}.json"


def label_path(root: Path, task: str, split: str, index: int) -> Path:
    return root / task / "labels" / split / f"{frame_stem(split, index)}.txt"


def frame_done(root: Path, split: str, index: int) -> bool:
    """A frame is complete when its meta file exists (it is written last)."""
    return meta_path(root, split, index).is_file()


def prepare_root(root: Path) -> None:
    """Create the top folders (a file in the way is an InputError)."""
    try:
        (root / "images").mkdir(parents=True, exist_ok=True)
        for task in TASKS:
            (root / task / "labels").mkdir(parents=True, exist_ok=True)
            (root / task / "images").mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot prepare the dataset folder {root}: {exc}") from None


def link_image(root: Path, split: str, name: str) -> None:
    """``<task>/images/<split>/<name>`` -> ``../../../images/<split>/<name>`` for each task."""
    target = Path("..") / ".." / ".." / "images" / split / name
    for task in TASKS:
        link = root / task / "images" / split / name
        if link.is_symlink():
            if os.readlink(link) == str(target):
                continue
            link.unlink()
        link.parent.mkdir(parents=True, exist_ok=True)
        tmp = link.with_name(f".{name}.tmp")
        if tmp.is_symlink() or tmp.exists():
            tmp.unlink()
        tmp.symlink_to(target)
        os.replace(tmp, link)


def link_all_images(root: Path) -> int:
    """(Re)create the per-task links of every image in ``root/images``."""
    n = 0
    for split in SPLITS:
        d = root / "images" / split
        if d.is_dir():
            for f in sorted(d.iterdir()):
                if f.is_file() and not f.name.startswith("."):
                    link_image(root, split, f.name)
                    n += 1
    return n


def _encode(img_rgb: np.ndarray, fmt: str, quality: int) -> bytes:
    import cv2

    bgr = np.ascontiguousarray(img_rgb[:, :, ::-1])
    if fmt == "png":
        ok, buf = cv2.imencode(".png", bgr, [cv2.IMWRITE_PNG_COMPRESSION, 3])
    else:
        ok, buf = cv2.imencode(".jpg", bgr, [cv2.IMWRITE_JPEG_QUALITY, int(quality)])
    if not ok:
        raise InputError(f"could not encode a {fmt} image")
    return buf.tobytes()


def encode_png(img: np.ndarray) -> bytes:
    import cv2

    ok, buf = cv2.imencode(".png", img)
    if not ok:
        raise InputError("could not encode a png image")
    return buf.tobytes()


def write_frame(root: Path, sample: FrameSample, *, fmt: str, quality: int) -> None:
    """Write one frame's files; the meta file goes last (the completion marker)."""
    s, i = sample.split, sample.index
    img = atomic_write_bytes(image_path(root, s, i, fmt), _encode(sample.rgb, fmt, quality))
    link_image(root, s, img.name)
    det = "".join(detection_line(lb) + "\n" for lb in sample.labels)
    seg = "".join(segmentation_line(lb, class_id=0) + "\n" for lb in sample.labels)
    seg_items = "".join(segmentation_line(lb) + "\n" for lb in sample.labels)
    objects = "".join(detection_line(lb, class_id=0) + "\n" for lb in sample.labels)
    for task, text in (
        ("det", det),
        ("seg", seg),
        ("seg-items", seg_items),
        ("det-objects", objects),
    ):
        atomic_write_text(label_path(root, task, s, i), text)
    stem = frame_stem(s, i)
    atomic_write_bytes(root / "instances" / s / f"{stem}.png", encode_png(sample.instances))
    if sample.depth is not None:
        import io

        buf = io.BytesIO()
        np.save(buf, sample.depth.astype(np.float16))
        atomic_write_bytes(root / "depth" / s / f"{stem}.npy", buf.getvalue())
    meta = dict(sample.meta, image=f"images/{s}/{stem}.{fmt}")
    atomic_write_text(meta_path(root, s, i), json.dumps(meta, indent=1) + "\n")


def data_yaml(root: Path, task: str, class_names: tuple[str, ...]) -> str:
    """The Ultralytics ``data.yaml`` text of one label set (splits that exist only)."""
    if task not in TASKS:
        raise InputError(f"task must be one of {', '.join(TASKS)}, got {task!r}")
    names = ("object",) if task in AGNOSTIC_TASKS else tuple(class_names)
    # no "path:" key: Ultralytics then takes the folder of this file as the root, so the
    # dataset can be moved or merged without rewriting it
    lines = [f"# lightgrasp {task} dataset (written by `lightgrasp dataset`; see docs/dataset.md)"]
    for split in SPLITS:
        if (root / "images" / split).is_dir():
            lines.append(f"{split}: images/{split}")
    if not any(line.startswith("train:") for line in lines):
        # Ultralytics needs train and val keys; point them at what exists
        first = next((s for s in SPLITS if (root / "images" / s).is_dir()), "train")
        lines.append(f"train: images/{first}")
    if not any(line.startswith("val:") for line in lines):
        lines.append(f"val: images/{'test' if (root / 'images' / 'test').is_dir() else 'train'}")
    lines.append(f"nc: {len(names)}")
    lines.append("names:")
    lines += [f"  {k}: {n}" for k, n in enumerate(names)]
    return "\n".join(lines) + "\n"


def write_data_yamls(root: Path, class_names: tuple[str, ...]) -> list[Path]:
    out = []
    for task in TASKS:
        out.append(atomic_write_text(root / task / "data.yaml", data_yaml(root, task, class_names)))
    return out


def count_frames(root: Path) -> dict[str, int]:
    """Complete frames per split (meta files present)."""
    out = {}
    for split in SPLITS:
        d = root / "meta" / split
        out[split] = len(list(d.glob(f"{split}_*.json"))) if d.is_dir() else 0
    return out


def read_summary(root: Path) -> dict[str, Any]:
    p = root / "dataset.json"
    if not p.is_file():
        return {}
    try:
        return json.loads(p.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError):
        return {}


def write_summary(root: Path, summary: dict[str, Any]) -> Path:
    return atomic_write_text(root / "dataset.json", json.dumps(summary, indent=2) + "\n")
