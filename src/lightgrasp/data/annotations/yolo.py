"""YOLO text labels for CVAT and Label Studio (one ``.txt`` per image, normalised).

Lines: ``class cx cy w h`` (a box) or ``class x1 y1 x2 y2 ...`` (a polygon, at least 3
vertices; Ultralytics' segmentation format), coordinates divided by the image width /
height, class = the index into the class list. Layouts:

- CVAT "Ultralytics YOLO Segmentation 1.0" (written for ``--tool cvat``): ``data.yaml``
  (``names: {0: ...}``, ``path: .``, ``train: images/train``), ``train.txt``,
  ``images/train/``, ``labels/train/``. A box with no mask is written as its rectangle
  (the format has polygons only).
- CVAT "YOLO 1.1" (read only; boxes only): ``obj.names``, ``obj.data``, ``train.txt``,
  ``obj_train_data/*.txt``.
- Label Studio "YOLO" (written for ``--tool labelstudio``): ``classes.txt``,
  ``notes.json``, ``images/``, ``labels/``; boxes as box lines, masks as polygon lines.

Reading needs each image's size (from the recording) to undo the normalisation.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from lightgrasp.data.annotations.model import (
    AnnotatedImage,
    Annotation,
    AnnotationSet,
    mask_box,
    mask_polygons,
    polygons_mask,
)
from lightgrasp.errors import InputError
from lightgrasp.io import atomic_write_text

YOLO_TOOLS = ("cvat", "labelstudio")


def _f(v: float) -> str:
    return f"{min(max(float(v), 0.0), 1.0):.6f}"


def label_lines(img: AnnotatedImage, aset: AnnotationSet, *, tool: str) -> list[str]:
    """The YOLO lines of one image (see the module docstring)."""
    w, h = img.width, img.height
    out = []
    for a in img.annotations:
        c = aset.class_id(a.name)
        x1, y1, x2, y2 = a.box
        if a.mask is None and tool == "labelstudio":
            vals = [(x1 + x2) / 2 / w, (y1 + y2) / 2 / h, (x2 - x1) / w, (y2 - y1) / h]
        elif a.mask is None:  # the box's pixels: vertices at the last pixel's index
            xr, yb = max(x2 - 1, x1), max(y2 - 1, y1)
            vals = [x1 / w, y1 / h, xr / w, y1 / h, xr / w, yb / h, x1 / w, yb / h]
        else:
            poly = mask_polygons(a.mask, largest_only=True)[0] / np.array([w, h])
            vals = poly.reshape(-1).tolist()
        out.append(f"{c} " + " ".join(_f(v) for v in vals))
    return out


def write_yolo(aset: AnnotationSet, out: Path, *, tool: str) -> list[Path]:
    """The label files and class lists of ``tool``'s YOLO layout under ``out`` (the
    images are copied in by the caller: ``image_dir(out, tool)``); returns the files."""
    if tool not in YOLO_TOOLS:
        raise InputError(f"YOLO export: tool must be one of {', '.join(YOLO_TOOLS)}, got {tool!r}")
    labels = out / ("labels/train" if tool == "cvat" else "labels")
    written = []
    for img in aset.images:
        text = "".join(line + "\n" for line in label_lines(img, aset, tool=tool))
        written.append(atomic_write_text(labels / f"{Path(img.file_name).stem}.txt", text))
    if tool == "cvat":
        names = "".join(f"  {k}: {n}\n" for k, n in enumerate(aset.classes))
        written.append(atomic_write_text(
            out / "data.yaml", f"path: .\ntrain: images/train\nnames:\n{names}"))  # fmt: skip
        lst = "".join(f"images/train/{i.file_name}\n" for i in aset.images)
        written.append(atomic_write_text(out / "train.txt", lst))
    else:
        written.append(atomic_write_text(out / "classes.txt", "\n".join(aset.classes) + "\n"))
        notes = {"categories": [{"id": k, "name": n} for k, n in enumerate(aset.classes)],
                 "info": {"contributor": "lightgrasp", "version": "1.0"}}  # fmt: skip
        written.append(atomic_write_text(out / "notes.json", json.dumps(notes, indent=2)))
    return written


def image_dir(out: Path, tool: str) -> Path:
    return out / ("images/train" if tool == "cvat" else "images")


def _class_names(root: Path) -> tuple[tuple[str, ...], list[Path]]:
    """(class names, label files) of whichever YOLO layout ``root`` holds."""
    import yaml

    if (root / "obj.names").is_file():
        text = (root / "obj.names").read_text(encoding="utf-8")
        return tuple(s.strip() for s in text.splitlines() if s.strip()), sorted(
            root.glob("obj_*_data/*.txt")
        )
    if (root / "data.yaml").is_file():
        doc = yaml.safe_load((root / "data.yaml").read_text(encoding="utf-8")) or {}
        names = doc.get("names")
        if isinstance(names, dict):
            names = [names[k] for k in sorted(names, key=int)]
        if not isinstance(names, list):
            raise InputError(f"{root / 'data.yaml'}: 'names' must be a list or a mapping")
        return tuple(str(n) for n in names), sorted((root / "labels").rglob("*.txt"))
    if (root / "classes.txt").is_file():
        text = (root / "classes.txt").read_text(encoding="utf-8")
        return tuple(s.strip() for s in text.splitlines() if s.strip()), sorted(
            (root / "labels").rglob("*.txt")
        )
    raise InputError(f"{root}: no obj.names, data.yaml or classes.txt: not a YOLO export")


def _parse_line(line: str, names: tuple[str, ...], w: int, h: int, where: str) -> Annotation:
    parts = line.split()
    try:
        c, vals = int(parts[0]), np.array([float(v) for v in parts[1:]])
    except (ValueError, IndexError):
        raise InputError(f"{where}: not 'class values...': {line!r}") from None
    if not 0 <= c < len(names):
        raise InputError(f"{where}: class {c} is not in the {len(names)} class names")
    if len(vals) == 4:
        cx, cy, bw, bh = vals * np.array([w, h, w, h])
        return Annotation(names[c], (cx - bw / 2, cy - bh / 2, cx + bw / 2, cy + bh / 2))
    if len(vals) < 6 or len(vals) % 2:
        raise InputError(f"{where}: {len(vals)} values: neither a box (4) nor a polygon")
    mask = polygons_mask([vals.reshape(-1, 2) * np.array([w, h])], h, w)
    if not mask.any():
        raise InputError(f"{where}: the polygon covers no pixel")
    return Annotation(names[c], mask_box(mask), mask)


def read_yolo(root: Path, sizes: dict[str, tuple[str, int, int]]) -> AnnotationSet:
    """A YOLO export folder -> labels; ``sizes``: image stem -> (file name, W, H) of the
    recording's images (a label file for another image is an InputError)."""
    names, files = _class_names(root)
    unknown = [f.name for f in files if f.stem not in sizes]
    if unknown:
        raise InputError(f"{root}: label files for images not in the recording: {unknown[:5]}")
    images = []
    for f in files:
        fname, w, h = sizes[f.stem]
        lines = [s for s in f.read_text(encoding="utf-8").splitlines() if s.strip()]
        anns = tuple(_parse_line(s, names, w, h, f"{f.name}:{n}") for n, s in enumerate(lines, 1))
        images.append(AnnotatedImage(fname, w, h, anns))
    return AnnotationSet(tuple(images), names)
