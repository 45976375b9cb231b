"""The ``seg-crops`` label set: box-prompt crops for the class-agnostic crop segmenter.

The default perception pipeline (``two-stage-crop``) runs the segmenter on a crop around
the detector's box (:func:`lightgrasp.perception.models.prompt.crop_region`: the box plus
a margin, at least the segmenter's input size in image pixels, so small items are seen
at full resolution). A segmenter trained on whole frames letterboxed to 320 px sees items
at half that scale. This module cuts the same crops out of a rendered dataset (images +
instance maps, no rendering) so the segmenter is trained on what it sees at run time:

- per frame, up to ``per_frame`` labelled items (drawn from the frame's seed) are the
  prompts; their tight box is jittered as a detector would (``box_jitter`` x the box
  size per side) before the crop region is taken with the runtime's own function;
- every labelled item inside the crop gets a polygon (class 0, ``object``) when at least
  ``min_pixels`` of it and ``min_fraction`` of its visible pixels are inside;
  distractors stay unlabelled, as in the ``seg`` set.

Writes ``DIR/seg-crops/{images,labels}/<split>/<stem>_<k>.{png,txt}``, ``data.yaml``
and ``crops.json`` (the source frame, prompt instance and crop region of every crop).
Deterministic per frame; existing crops are kept, so an interrupted run is restarted.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from lightgrasp.data.labels import ObjectLabel, keep_label, mask_polygon, segmentation_line
from lightgrasp.errors import InputError
from lightgrasp.io import atomic_write_text
from lightgrasp.perception.models.prompt import crop_region

LABEL_SET = "seg-crops"
SPLIT_IDS = {"train": 0, "val": 1, "test": 2}


@dataclass(frozen=True)
class CropOptions:
    """How crops are cut (defaults: the runtime's crop, a 256x256 segmenter input)."""

    data: Path
    splits: tuple[str, ...] = ("train", "val", "test")
    per_frame: int = 2
    margin: float = 0.25
    min_size: tuple[int, int] = (256, 256)  # (h, w): the segmenter's input at zoom 1
    box_jitter: float = 0.05
    min_pixels: int = 40
    min_fraction: float = 0.3
    seed: int = 0

    def __post_init__(self) -> None:
        if not 1 <= self.per_frame <= 16:
            raise InputError(f"per_frame must be in [1, 16], got {self.per_frame}")
        if not 0.0 <= self.box_jitter <= 0.5:
            raise InputError(f"box_jitter must be in [0, 0.5], got {self.box_jitter}")
        if not (self.min_size[0] >= 32 and self.min_size[1] >= 32):
            raise InputError(f"min_size must be at least 32x32, got {self.min_size}")
        for s in self.splits:
            if s not in SPLIT_IDS:
                raise InputError(f"unknown split {s!r} (train, val, test)")


def _read_png(path: Path, flags: int) -> np.ndarray:
    import cv2

    img = cv2.imread(str(path), flags)
    if img is None:
        raise InputError(f"cannot read {path}")
    return img


def _write_png(path: Path, img: np.ndarray) -> None:
    import cv2

    ok, buf = cv2.imencode(".png", img)
    if not ok:
        raise InputError(f"cannot encode {path}")
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_bytes(buf.tobytes())
    os.replace(tmp, path)


def tight_box(mask: np.ndarray) -> np.ndarray:
    """``[x1, y1, x2, y2]`` in continuous pixels of a non-empty mask."""
    ys, xs = np.nonzero(mask)
    return np.array([xs.min(), ys.min(), xs.max() + 1, ys.max() + 1], dtype=float)


def jitter_box(box: np.ndarray, rng: np.random.Generator, sigma: float) -> np.ndarray:
    """Each side moved by N(0, sigma x the box size), kept non-empty."""
    w, h = box[2] - box[0], box[3] - box[1]
    d = rng.normal(0.0, sigma, 4) * np.array([w, h, w, h])
    out = box + d
    if out[2] - out[0] < 2 or out[3] - out[1] < 2:
        return box.copy()
    return out


def frame_crops(
    instances: np.ndarray, n_labels: int, opts: CropOptions, rng: np.random.Generator
) -> list[dict[str, Any]]:
    """The crops of one frame: prompt instance, crop region and the polygons inside."""
    H, W = instances.shape
    ids = [j for j in range(1, n_labels + 1) if np.any(instances == j)]
    if not ids:
        return []
    chosen = rng.permutation(ids)[: opts.per_frame]
    out = []
    for j in chosen:
        box = jitter_box(tight_box(instances == j), rng, opts.box_jitter)
        x1, y1, x2, y2 = crop_region(
            box.tolist(), (H, W), margin=opts.margin, min_size=opts.min_size
        )
        sub = instances[y1:y2, x1:x2]
        lines = []
        for k in ids:
            inside = sub == k
            n_in = int(np.count_nonzero(inside))
            n_all = int(np.count_nonzero(instances == k))
            if not keep_label(
                n_in, n_all, min_pixels=opts.min_pixels, min_fraction=opts.min_fraction
            ):
                continue
            poly = mask_polygon(inside)
            if poly is None:
                continue
            label = ObjectLabel(
                class_id=0,
                name="object",
                instance=int(k),
                box=(0.0, 0.0, 0.0, 0.0),
                polygon=poly,
                pixels=n_in,
                visible_fraction=n_in / max(n_all, 1),
            )
            lines.append(segmentation_line(label))
        out.append(
            {"prompt": int(j), "region": [int(x1), int(y1), int(x2), int(y2)], "lines": lines}
        )
    return out


def _stems(data: Path, split: str) -> list[str]:
    folder = data / "images" / split
    if not folder.is_dir():
        raise InputError(f"{folder} does not exist (render the dataset first)")
    return sorted(p.stem for p in folder.glob(f"{split}_*.png"))


def _split_crops(
    opts: CropOptions, split: str, bar: Any
) -> tuple[list[dict[str, Any]], dict[str, int]]:
    root = opts.data / LABEL_SET
    stems = _stems(opts.data, split)
    rows: list[dict[str, Any]] = []
    written = kept = labels = 0
    for stem in stems:
        bar.advance()
        meta = json.loads((opts.data / "meta" / split / f"{stem}.json").read_text("utf-8"))
        idx = int(stem.rsplit("_", 1)[1])
        rng = np.random.default_rng([opts.seed, SPLIT_IDS[split], idx])
        inst = _read_png(opts.data / "instances" / split / f"{stem}.png", 0)
        img = None
        for k, c in enumerate(frame_crops(inst, len(meta.get("labels", [])), opts, rng)):
            name = f"{stem}_{k}"
            img_path = root / "images" / split / f"{name}.png"
            lbl_path = root / "labels" / split / f"{name}.txt"
            labels += len(c["lines"])
            rows.append({"crop": name, "frame": stem, "prompt": c["prompt"], "region": c["region"]})
            if img_path.is_file() and lbl_path.is_file():
                kept += 1
                continue
            if img is None:
                img = _read_png(opts.data / "images" / split / f"{stem}.png", 1)
            x1, y1, x2, y2 = c["region"]
            _write_png(img_path, img[y1:y2, x1:x2])
            atomic_write_text(lbl_path, "".join(line + "\n" for line in c["lines"]))
            written += 1
    counts = {
        "frames": len(stems),
        "crops": len(rows),
        "written": written,
        "kept": kept,
        "labels": labels,
    }
    return rows, counts


def make_crops(opts: CropOptions, *, show_progress: bool = True) -> dict[str, Any]:
    """Cut the crops of every split; returns the options and counts per split."""
    from lightgrasp.bench.progress import progress_bar

    root = opts.data / LABEL_SET
    index: dict[str, list[dict[str, Any]]] = {}
    counts: dict[str, dict[str, int]] = {}
    for split in opts.splits:
        n = len(_stems(opts.data, split))
        with progress_bar(n, f"crops {split}", enabled=show_progress) as bar:
            index[split], counts[split] = _split_crops(opts, split, bar)
    atomic_write_text(
        root / "data.yaml",
        "# lightgrasp seg-crops dataset (written by `lightgrasp dataset crops`; see "
        "docs/dataset.md)\n"
        + "".join(f"{s}: images/{s}\n" for s in ("train", "val", "test"))
        + "nc: 1\nnames:\n  0: object\n",
    )
    summary: dict[str, Any] = {
        "options": {
            "per_frame": opts.per_frame,
            "margin": opts.margin,
            "min_size_hw": list(opts.min_size),
            "box_jitter": opts.box_jitter,
            "min_pixels": opts.min_pixels,
            "min_fraction": opts.min_fraction,
            "seed": opts.seed,
        },
        "counts": counts,
    }
    old: dict[str, Any] = {}
    if (root / "crops.json").is_file():
        old = json.loads((root / "crops.json").read_text("utf-8"))
    summary["crops"] = dict(old.get("crops", {}), **index)
    atomic_write_text(root / "crops.json", json.dumps(summary))
    return {"options": summary["options"], "counts": counts}


def splits_arg(split: str) -> tuple[str, ...]:
    return ("train", "val", "test") if split == "all" else (split,)


__all__ = ["CropOptions", "LABEL_SET", "frame_crops", "make_crops", "splits_arg"]
