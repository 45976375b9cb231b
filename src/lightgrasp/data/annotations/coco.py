"""COCO instances JSON for CVAT ("COCO 1.0") and Label Studio ("COCO" export).

Both tools: ``images`` (``id``, ``file_name``, ``width``, ``height``), ``categories``
(``id``, ``name``), ``annotations`` (``image_id``, ``category_id``, ``bbox`` = ``[x, y,
w, h]`` in pixels from the top-left corner, ``area``, ``iscrowd``, ``segmentation``).
Their quirks:

- CVAT: ids start at 1; ``file_name`` is the uploaded image's name; a polygon is
  ``segmentation: [[x1, y1, x2, y2, ...], ...]`` with ``iscrowd: 0``, a mask is an
  uncompressed RLE ``{"size": [H, W], "counts": [...]}`` with ``iscrowd: 1``; a box alone
  has ``segmentation: []``; ``attributes: {"occluded": false}``. Import takes a
  ``.json`` or a zip holding ``annotations/instances_<subset>.json``.
- Label Studio: ids start at 0; ``file_name`` is ``images/<upload prefix>-<name>``;
  masks only as polygons.

Reading accepts either (and compressed RLE strings); classes are matched by name, never
by id.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from lightgrasp.data.annotations.model import (
    AnnotatedImage,
    Annotation,
    AnnotationSet,
    mask_polygons,
    polygons_mask,
    strip_upload_name,
)
from lightgrasp.data.annotations.rle import decode_rle, encode_rle
from lightgrasp.errors import InputError

TOOLS = ("cvat", "labelstudio", "lightgrasp")
"""COCO flavours: the two tools', and lightgrasp's own (pre-labels: RLE + scores)."""
MASK_MODES = ("polygon", "rle")


def _first_id(tool: str) -> int:
    if tool not in TOOLS:
        raise InputError(f"tool must be one of {', '.join(TOOLS)}, got {tool!r}")
    return 0 if tool == "labelstudio" else 1


def _segmentation(a: Annotation, tool: str, masks: str) -> tuple[Any, int]:
    """(segmentation, iscrowd) of one annotation in the tool's flavour."""
    if a.mask is None:
        return [], 0
    if tool == "lightgrasp" or (masks == "rle" and tool == "cvat"):
        return encode_rle(a.mask, compressed=tool == "lightgrasp"), 1
    polys = mask_polygons(a.mask)
    return [[round(float(v), 2) for v in p.reshape(-1)] for p in polys], 0


def _annotation_json(a: Annotation, ann_id: int, img_id: int, cat_id: int, tool: str,
                     masks: str) -> dict[str, Any]:  # fmt: skip
    x1, y1, x2, y2 = a.box
    seg, crowd = _segmentation(a, tool, masks)
    area = float(np.count_nonzero(a.mask)) if a.mask is not None else (x2 - x1) * (y2 - y1)
    out: dict[str, Any] = {
        "id": ann_id,
        "image_id": img_id,
        "category_id": cat_id,
        "segmentation": seg,
        "area": round(area, 2),
        "bbox": [round(x1, 2), round(y1, 2), round(x2 - x1, 2), round(y2 - y1, 2)],
        "iscrowd": crowd,
    }
    if tool == "cvat":
        out["attributes"] = {"occluded": False}
    if tool == "labelstudio":
        out["ignore"] = 0
    if a.score is not None:
        out["score"] = round(float(a.score), 4)
    return out


def to_coco(aset: AnnotationSet, *, tool: str = "cvat", masks: str = "polygon") -> dict[str, Any]:
    """The COCO instances document of ``aset`` in ``tool``'s flavour."""
    first = _first_id(tool)
    if masks not in MASK_MODES:
        raise InputError(f"masks must be one of {', '.join(MASK_MODES)}, got {masks!r}")
    prefix = "images/" if tool == "labelstudio" else ""
    cats = [{"id": first + k, "name": n, "supercategory": ""} for k, n in enumerate(aset.classes)]
    images: list[dict[str, Any]] = []
    anns: list[dict[str, Any]] = []
    for i, img in enumerate(aset.images):
        images.append({"id": first + i, "file_name": prefix + img.file_name,
                       "width": img.width, "height": img.height})  # fmt: skip
        for a in img.annotations:
            cat = first + aset.class_id(a.name)
            anns.append(_annotation_json(a, first + len(anns), first + i, cat, tool, masks))
    info = {"description": "lightgrasp pre-labels", "contributor": "lightgrasp"}
    return {"info": info, "licenses": [], "categories": cats, "images": images,
            "annotations": anns}  # fmt: skip


def _need(doc: Any, key: str, kind: type) -> Any:
    value = doc.get(key) if isinstance(doc, dict) else None
    if not isinstance(value, kind):
        raise InputError(f"COCO: '{key}' must be a {kind.__name__}")
    return value


def _mask_of(seg: Any, h: int, w: int) -> np.ndarray | None:
    if seg in (None, [], {}):
        return None
    if isinstance(seg, dict):
        m = decode_rle(seg)
        if m.shape != (h, w):
            raise InputError(f"COCO: an RLE mask is {m.shape}, its image {(h, w)}")
        return m
    if isinstance(seg, list):
        polys = [p for p in seg if isinstance(p, list) and len(p) >= 6]
        poly = polygons_mask(polys, h, w) if polys else None
        return poly if poly is not None and poly.any() else None
    raise InputError(f"COCO: segmentation must be polygons or RLE, got {type(seg).__name__}")


def _annotation(raw: Any, names: dict[int, str], h: int, w: int) -> Annotation:
    try:
        x, y, bw, bh = (float(v) for v in raw["bbox"])
        name = names[int(raw["category_id"])]
    except KeyError as exc:
        raise InputError(f"COCO annotation {raw.get('id')}: unknown or missing {exc}") from None
    except (TypeError, ValueError):
        raise InputError(f"COCO annotation {raw.get('id')}: bbox must be [x, y, w, h]") from None
    mask = _mask_of(raw.get("segmentation"), h, w)
    score = raw.get("score")
    return Annotation(name, (x, y, x + bw, y + bh), mask, None if score is None else float(score))


def from_coco(doc: Any) -> AnnotationSet:
    """Read a COCO instances document (either tool's flavour)."""
    cats = _need(doc, "categories", list)
    try:
        names = {int(c["id"]): str(c["name"]) for c in cats}
    except (KeyError, TypeError, ValueError):
        raise InputError("COCO: every category needs an id and a name") from None
    by_img: dict[int, list[Any]] = {}
    for raw in _need(doc, "annotations", list):
        by_img.setdefault(int(raw.get("image_id", -1)), []).append(raw)
    images = []
    for im in _need(doc, "images", list):
        try:
            iid, h, w = int(im["id"]), int(im["height"]), int(im["width"])
            fname = strip_upload_name(str(im["file_name"]))
        except (KeyError, TypeError, ValueError):
            raise InputError("COCO: every image needs id, file_name, width, height") from None
        anns = tuple(_annotation(a, names, h, w) for a in by_img.pop(iid, []))
        images.append(AnnotatedImage(fname, w, h, anns))
    if by_img:
        raise InputError(f"COCO: annotations refer to unknown image ids {sorted(by_img)[:5]}")
    return AnnotationSet(tuple(images), tuple(names[k] for k in sorted(names)))
