"""Label Studio's JSON tasks: pre-annotations in, corrected annotations out.

A task is ``{"data": {"image": URL}, "predictions": [{"model_version", "score",
"result": [...]}]}`` on import; an export adds ``"annotations": [{"result": [...],
"was_cancelled": false, ...}]``. A region of ``result``:

- ``rectanglelabels``: ``value = {x, y, width, height, rotation, rectanglelabels}``
  with ``x, y`` the top-left corner, all in **percent** of ``original_width`` /
  ``original_height``;
- ``polygonlabels``: ``value = {points: [[x%, y%], ...], closed, polygonlabels}``.

``from_name`` / ``to_name`` must match the project's labeling config
(:func:`labeling_config`: ``box`` and ``mask`` on the image ``image``). Rotated
rectangles and brush (RLE) masks are refused with a message: draw unrotated boxes and
polygons. Export writes one region per object (a polygon when it has a mask, else a
rectangle); import reads the last annotation that was not cancelled, or with
``use_predictions`` a task's first prediction when nobody annotated it.
"""

from __future__ import annotations

from typing import Any
from xml.sax.saxutils import quoteattr

import numpy as np

from lightgrasp.data.annotations.model import (
    AnnotatedImage,
    Annotation,
    AnnotationSet,
    mask_box,
    mask_polygons,
    polygons_mask,
    strip_upload_name,
)
from lightgrasp.errors import InputError

DEFAULT_IMAGE_PREFIX = "/data/local-files/?d="


def labeling_config(classes: tuple[str, ...]) -> str:
    """The labeling config XML the exported tasks are written for."""
    labels = "".join(f"    <Label value={quoteattr(n)}/>\n" for n in classes)
    return (
        "<View>\n  <Image name=\"image\" value=\"$image\" zoomControl=\"true\"/>\n"
        f"  <RectangleLabels name=\"box\" toName=\"image\">\n{labels}  </RectangleLabels>\n"
        f"  <PolygonLabels name=\"mask\" toName=\"image\">\n{labels}  </PolygonLabels>\n"
        "</View>\n"
    )  # fmt: skip


def _region(a: Annotation, k: int, w: int, h: int) -> dict[str, Any]:
    base: dict[str, Any] = {"id": f"r{k}", "to_name": "image", "original_width": w,
                            "original_height": h, "image_rotation": 0}  # fmt: skip
    if a.mask is not None:
        poly = mask_polygons(a.mask, largest_only=True)[0] * np.array([100.0 / w, 100.0 / h])
        value = {"points": [[round(float(x), 4), round(float(y), 4)] for x, y in poly],
                 "closed": True, "polygonlabels": [a.name]}  # fmt: skip
        region = dict(base, type="polygonlabels", from_name="mask", value=value)
    else:
        x1, y1, x2, y2 = a.box
        value = {"x": 100 * x1 / w, "y": 100 * y1 / h, "width": 100 * (x2 - x1) / w,
                 "height": 100 * (y2 - y1) / h, "rotation": 0,
                 "rectanglelabels": [a.name]}  # fmt: skip
        region = dict(base, type="rectanglelabels", from_name="box", value=value)
    if a.score is not None:
        region["score"] = round(float(a.score), 4)
    return region


def to_tasks(
    aset: AnnotationSet, *, image_prefix: str = DEFAULT_IMAGE_PREFIX
) -> list[dict[str, Any]]:
    """One task per image with the labels as a prediction (pre-annotations)."""
    tasks = []
    for img in aset.images:
        result = [_region(a, k, img.width, img.height) for k, a in enumerate(img.annotations)]
        scores = [a.score for a in img.annotations if a.score is not None]
        pred = {"model_version": "lightgrasp-prelabel", "result": result,
                "score": round(float(min(scores)), 4) if scores else 1.0}  # fmt: skip
        tasks.append({"data": {"image": image_prefix + img.file_name}, "predictions": [pred]})
    return tasks


def _size(region: dict[str, Any], fallback: tuple[int, int] | None, where: str) -> tuple[int, int]:
    w, h = region.get("original_width"), region.get("original_height")
    if w and h:
        return int(w), int(h)
    if fallback is None:
        raise InputError(f"{where}: no original_width / original_height and no such image")
    return fallback


def _from_region(region: dict[str, Any], w: int, h: int, where: str) -> Annotation | None:
    kind, v = region.get("type"), region.get("value") or {}
    if kind == "brushlabels":
        raise InputError(f"{where}: brush masks are not read: draw the masks as polygons")
    if kind == "rectanglelabels":
        if abs(float(v.get("rotation", 0) or 0)) > 1e-6:
            raise InputError(f"{where}: a rotated rectangle: draw boxes without rotation")
        x1, y1 = float(v["x"]) * w / 100, float(v["y"]) * h / 100
        x2, y2 = x1 + float(v["width"]) * w / 100, y1 + float(v["height"]) * h / 100
        return Annotation(str(v["rectanglelabels"][0]), (x1, y1, x2, y2))
    if kind == "polygonlabels":
        pts = np.asarray(v["points"], dtype=float) * np.array([w / 100, h / 100])
        mask = polygons_mask([pts], h, w)
        if not mask.any():
            raise InputError(f"{where}: the polygon covers no pixel")
        return Annotation(str(v["polygonlabels"][0]), mask_box(mask), mask)
    return None  # other controls (choices, text...) are not labels of objects


def _result(task: dict[str, Any], use_predictions: bool) -> list[Any] | None:
    done = [a for a in task.get("annotations") or [] if not a.get("was_cancelled")]
    if done:
        return list(done[-1].get("result") or [])
    preds = task.get("predictions") or []
    return list(preds[0].get("result") or []) if use_predictions and preds else None


def from_tasks(doc: Any, sizes: dict[str, tuple[int, int]], *,
               use_predictions: bool = False) -> tuple[AnnotationSet, list[str]]:  # fmt: skip
    """Exported tasks -> (labels, names of the images nobody annotated). ``sizes``: file
    name -> (W, H), for regions that do not carry their image size."""
    if not isinstance(doc, list):
        raise InputError("Label Studio JSON: expected a list of tasks")
    images, skipped, names = [], [], set()
    for n, task in enumerate(doc):
        try:
            fname = strip_upload_name(str(task["data"]["image"]))
        except (KeyError, TypeError):
            raise InputError(f"Label Studio task {n}: no data.image") from None
        result = _result(task, use_predictions)
        if result is None:
            skipped.append(fname)
            continue
        anns = []
        for k, region in enumerate(result):
            where = f"task {task.get('id', n)} region {k}"
            w, h = _size(region, sizes.get(fname), where)
            try:
                a = _from_region(region, w, h, where)
            except (KeyError, IndexError, TypeError, ValueError) as exc:
                raise InputError(f"{where}: bad value ({exc!r})") from None
            if a is not None:
                anns.append(a)
                names.add(a.name)
        w, h = sizes.get(fname) or _size(result[0], None, f"task {n}")
        images.append(AnnotatedImage(fname, w, h, tuple(anns)))
    return AnnotationSet(tuple(images), tuple(sorted(names))), skipped
