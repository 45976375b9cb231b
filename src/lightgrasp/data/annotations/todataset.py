"""Corrected labels of a recording -> a dataset folder laid out like the rendered ones.

Each labelled image of the recording becomes frame ``<split>_<index>`` of the dataset
(docs/dataset.md): ``images/`` (the PNG as recorded), ``instances/`` (uint8, instance
j = label line j; masks painted largest first so a smaller object in front stays
visible), ``depth/`` (float16, from the recording), ``det`` / ``seg`` / ``seg-items``
labels, the ``seg-crops`` set and a meta file with ``"source": "real"``, the recording
frame, ``q`` and ``cam2base``. Objects with a box and no mask get a detector label
only (meta ``"mask": false``; they are not scored by the mask IoU).

Indices start at :data:`REAL_FIRST_INDEX`, far above rendered frames' (which count up
from 0), so ``lightgrasp dataset merge`` can join real and rendered sets. Importing the
same recording frame again rewrites its frame (matched by recording and file name).
Splits: ``auto`` puts about 15 % each in val and test (at least one each from 3
frames), chosen by a hash of the file name, so a frame keeps its split.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from lightgrasp.data.annotations.model import AnnotatedImage, Annotation, AnnotationSet
from lightgrasp.data.layout import (
    encode_png,
    label_path,
    link_image,
    meta_path,
    prepare_root,
    read_summary,
    write_data_yamls,
    write_summary,
)
from lightgrasp.data.seeds import SPLITS, frame_stem
from lightgrasp.errors import InputError
from lightgrasp.io import atomic_write_bytes, atomic_write_text

REAL_FIRST_INDEX = 5_000_000
SPLIT_CHOICES = ("auto", *SPLITS)


@dataclass(frozen=True)
class ImportOptions:
    recording: Path
    out: Path
    classes: tuple[str, ...]  # the dataset's classes (the item catalogue's names)
    split: str = "auto"
    skip_unknown: bool = False
    label_file: str = ""
    label_kind: str = ""

    def __post_init__(self) -> None:
        if self.split not in SPLIT_CHOICES:
            raise InputError(
                f"--split must be one of {', '.join(SPLIT_CHOICES)}, got {self.split!r}"
            )


def assign_splits(names: list[str], split: str) -> dict[str, str]:
    """File name -> split (see the module docstring)."""
    if split != "auto":
        return dict.fromkeys(names, split)
    order = sorted(names, key=lambda n: hashlib.sha1(n.encode()).hexdigest())
    n = len(order)
    k = max(1, round(0.15 * n)) if n >= 3 else 0
    return {
        name: ("test" if i < k else "val" if i < 2 * k else "train") for i, name in enumerate(order)
    }


def _existing(out: Path) -> tuple[dict[tuple[str, str], tuple[str, int]], int]:
    """(recording, file) -> (split, index) of the real frames already in ``out``, and
    the next free index."""
    seen, top = {}, REAL_FIRST_INDEX - 1
    for split in SPLITS:
        for p in sorted((out / "meta" / split).glob(f"{split}_*.json")):
            meta = json.loads(p.read_text(encoding="utf-8"))
            idx = int(meta.get("index", -1))
            rec = meta.get("recording") or {}
            if meta.get("source") == "real" and rec:
                seen[(str(rec.get("folder")), str(rec.get("file")))] = (split, idx)
            top = max(top, idx)
    return seen, top + 1


def _instances(
    img: AnnotatedImage, classes: tuple[str, ...]
) -> tuple[np.ndarray, list[Annotation]]:
    """The instance map and the objects in label order (masked, largest first; then
    box-only)."""
    masked = sorted((a for a in img.annotations if a.mask is not None),
                    key=lambda a: -int(np.count_nonzero(np.asarray(a.mask))))  # fmt: skip
    boxes = [a for a in img.annotations if a.mask is None]
    if len(masked) + len(boxes) > 254:
        raise InputError(f"{img.file_name}: more than 254 objects")
    inst = np.zeros((img.height, img.width), np.uint8)
    for j, a in enumerate(masked, 1):
        inst[a.mask] = j
    return inst, masked + boxes


def _label_lines(inst: np.ndarray, objects: list[Annotation], classes: tuple[str, ...],
                 w: int, h: int) -> tuple[list[str], list[str], list[dict[str, Any]]]:  # fmt: skip
    """(det lines, seg-items lines, meta labels); seg lines are seg-items with class 0."""
    from lightgrasp.data.labels import mask_polygon

    det, seg, meta = [], [], []
    for j, a in enumerate(objects, 1):
        c = classes.index(a.name)
        x1, y1, x2, y2 = (min(max(v, 0.0), lim) for v, lim in zip(a.box, (w, h, w, h), strict=True))
        det.append(f"{c} {(x1 + x2) / 2 / w:.6f} {(y1 + y2) / 2 / h:.6f} "
                   f"{(x2 - x1) / w:.6f} {(y2 - y1) / h:.6f}")  # fmt: skip
        mine = (inst == j) if a.mask is not None else np.zeros_like(inst, bool)
        pixels = int(np.count_nonzero(mine))
        poly = mask_polygon(mine) if pixels else None
        if poly is not None:
            seg.append(f"{c} " + " ".join(f"{min(max(v, 0.0), 1.0):.6f}" for v in poly.reshape(-1)))
        full = int(np.count_nonzero(a.mask)) if a.mask is not None else 0
        meta.append({"name": a.name, "class": c, "pixels": pixels, "mask": poly is not None,
                     "visible_fraction": round(pixels / full, 4) if full else 0.0})  # fmt: skip
    return det, seg, meta


def _write_frame(root: Path, split: str, index: int, img: AnnotatedImage, record: Any,
                 opts: ImportOptions) -> int:  # fmt: skip
    """Write one frame (meta last); returns its number of labels."""
    stem = frame_stem(split, index)
    data = (record.folder / img.file_name).read_bytes()
    atomic_write_bytes(root / "images" / split / f"{stem}.png", data)
    link_image(root, split, f"{stem}.png")
    inst, objects = _instances(img, opts.classes)
    det, seg_items, labels = _label_lines(inst, objects, opts.classes, img.width, img.height)
    seg = [("0" + line[line.index(" ") :]) for line in seg_items]
    for task, lines in (("det", det), ("seg", seg), ("seg-items", seg_items)):
        atomic_write_text(label_path(root, task, split, index), "".join(s + "\n" for s in lines))
    atomic_write_bytes(root / "instances" / split / f"{stem}.png", encode_png(inst))
    _write_depth(root / "depth" / split / f"{stem}.npy", record)
    meta = {"source": "real", "split": split, "index": index, "view": "real",
            "labels": labels, "image": f"images/{split}/{stem}.png",
            "size": [img.width, img.height],
            "recording": _recording_meta(record, img.file_name),
            "annotation": {"file": opts.label_file, "format": opts.label_kind}}  # fmt: skip
    atomic_write_text(meta_path(root, split, index), json.dumps(meta, indent=1) + "\n")
    return len(labels)


def _write_depth(path: Path, record: Any) -> None:
    import io

    src = record.folder / record.depth_file
    if not src.is_file():
        return
    buf = io.BytesIO()
    np.save(buf, np.load(src, allow_pickle=False).astype(np.float16))
    atomic_write_bytes(path, buf.getvalue())


def _recording_meta(record: Any, file_name: str) -> dict[str, Any]:
    cam2base = None if record.cam2base is None else np.round(record.cam2base, 9).tolist()
    return {"folder": record.folder.name, "file": file_name, "frame": record.stem,
            "side": record.side, "timestamp_s": record.timestamp_s,
            "q": None if record.q is None else list(record.q), "cam2base": cam2base}  # fmt: skip


def _known(labels: AnnotationSet, opts: ImportOptions) -> list[AnnotatedImage]:
    """The images with objects of unknown classes dropped (or an InputError)."""
    known = set(opts.classes)
    unknown = sorted({a.name for i in labels.images for a in i.annotations} - known)
    if unknown and not opts.skip_unknown:
        raise InputError(f"classes not in the item catalogue: {', '.join(unknown)} "
                         "(rename them in the tool, or pass --skip-unknown)")  # fmt: skip
    return [AnnotatedImage(i.file_name, i.width, i.height,
                           tuple(a for a in i.annotations if a.name in known))
            for i in labels.images]  # fmt: skip


def import_dataset(labels: AnnotationSet, opts: ImportOptions) -> dict[str, Any]:
    """Write the labelled images into ``opts.out``; returns counts per split."""
    from lightgrasp.data.annotations.files import recording_frames

    frames = recording_frames(opts.recording)
    images = _known(labels, opts)
    if not images:
        raise InputError("no labelled frames to import (Label Studio: nobody annotated; "
                         "--use-predictions takes the pre-labels as they are)")  # fmt: skip
    missing = [i.file_name for i in images if i.file_name not in frames]
    if missing:
        raise InputError(f"images not in the recording {opts.recording}: {missing[:5]}")
    prepare_root(opts.out)
    seen, nxt = _existing(opts.out)
    splits = assign_splits([i.file_name for i in images], opts.split)
    counts = {s: {"frames": 0, "labels": 0} for s in SPLITS}
    for img in images:
        split, index = seen.get((opts.recording.name, img.file_name), (splits[img.file_name], -1))
        if index < 0:
            index, nxt = nxt, nxt + 1
        counts[split]["frames"] += 1
        counts[split]["labels"] += _write_frame(
            opts.out, split, index, img, frames[img.file_name], opts
        )
    _finish(opts.out, opts.classes)
    return counts


def _finish(root: Path, classes: tuple[str, ...]) -> None:
    """data.yaml files, the summary and the seg-crops set of the splits present."""
    from lightgrasp.data.crops import CropOptions, make_crops
    from lightgrasp.data.layout import count_frames

    write_data_yamls(root, classes)
    summary = read_summary(root)
    frames = count_frames(root)
    summary.update({"frames": frames, "image_format": "png", "classes": list(classes)})
    summary.setdefault("sources", {})["real"] = "lightgrasp dataset import"
    write_summary(root, summary)
    present = tuple(s for s in SPLITS if frames[s])
    if present:
        make_crops(CropOptions(data=root, splits=present), show_progress=False)
