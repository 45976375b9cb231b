"""Weight-free segmentation inside a detection box, for users without a segmentation model.

- :func:`depth_segment`: the connected region of the depth around the box centre's
  median: pixels within ``range_m`` of that median, cut wherever neighbouring pixels
  jump by more than ``gap_m`` (a depth discontinuity), 4-connected to the centre.
  Needs valid depth on the object; fast (~1 ms). A support surface continuous with the
  object's base (the board in front of an upright can) can leak in near the box's
  bottom corners.
- :func:`grabcut_segment`: ``cv2.grabCut`` initialised with the box (colour models,
  graph cut) on a crop around it; no depth needed; ~10-50 ms.

Both return a full-size (H, W) bool mask restricted to the box (largest blob) and raise
:class:`~lightgrasp.perception.models.prompt.MaskRejectedError` when nothing usable is
found.
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

from lightgrasp.errors import InputError
from lightgrasp.perception.detections import box_pixels
from lightgrasp.perception.models.prompt import MaskRejectedError, crop_region

FALLBACKS = ("depth", "grabcut", "auto")


def _largest_blob(mask: np.ndarray, connectivity: int = 8) -> np.ndarray:
    n, labels, stats, _ = cv2.connectedComponentsWithStats(
        mask.view(np.uint8), connectivity=connectivity
    )
    if n <= 1:
        return np.zeros(mask.shape, bool)
    k = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    return labels == k


def _check_box(box: Sequence[float], shape: tuple[int, int]) -> tuple[int, int, int, int]:
    x1, y1, x2, y2 = box_pixels(box, shape)
    if x2 - x1 < 2 or y2 - y1 < 2:
        raise InputError(f"box {tuple(box)} covers fewer than 2 x 2 pixels of the image")
    return x1, y1, x2, y2


def depth_segment(
    depth: np.ndarray,
    box: Sequence[float],
    *,
    range_m: float = 0.12,
    gap_m: float = 0.015,
    core: float = 0.3,
    min_depth: float = 0.1,
    max_depth: float = 20.0,
) -> np.ndarray:
    """The object's mask inside ``box`` from planar depth (metres, NaN invalid)."""
    d = np.asarray(depth)
    if d.ndim != 2 or not np.issubdtype(d.dtype, np.number):
        raise InputError(f"depth must be a numeric (H, W) array, got {d.dtype} {d.shape}")
    if not (range_m > 0 and gap_m > 0 and 0 < core <= 1):
        raise InputError("range_m and gap_m must be > 0 and core in (0, 1]")
    x1, y1, x2, y2 = _check_box(box, d.shape)
    roi = d[y1:y2, x1:x2].astype(np.float32)
    with np.errstate(invalid="ignore"):
        valid = np.isfinite(roi) & (roi >= min_depth) & (roi <= max_depth)
    h, w = roi.shape
    cy0, cy1 = int(h * (1 - core) / 2), int(np.ceil(h * (1 + core) / 2))
    cx0, cx1 = int(w * (1 - core) / 2), int(np.ceil(w * (1 + core) / 2))
    centre = np.zeros_like(valid)
    centre[cy0:cy1, cx0:cx1] = True
    centre &= valid
    if not centre.any():
        raise MaskRejectedError("no valid depth in the centre of the box")
    ref = float(np.median(roi[centre]))
    z = np.where(valid, roi, np.inf)
    with np.errstate(invalid="ignore"):
        band = valid & (np.abs(z - ref) <= range_m)
        # Cut at discontinuities: a pixel whose right or lower neighbour jumps is an edge.
        jx = np.abs(np.diff(z, axis=1)) > gap_m
        jy = np.abs(np.diff(z, axis=0)) > gap_m
    edge = np.zeros_like(band)
    edge[:, :-1] |= jx
    edge[:-1, :] |= jy
    region = band & ~edge
    n, labels = cv2.connectedComponents(region.view(np.uint8), connectivity=4)
    if n <= 1:
        raise MaskRejectedError("no depth region around the box centre")
    seeds = labels[centre & region]
    if seeds.size == 0:
        raise MaskRejectedError("the box centre lies on a depth discontinuity")
    k = int(np.bincount(seeds, minlength=n)[1:].argmax()) + 1
    blob = labels == k
    # Give the edge pixels of the blob back (they belong to the near side of each jump).
    grown = cv2.dilate(blob.view(np.uint8), np.ones((3, 3), np.uint8)).view(bool)
    blob = blob | (grown & band & edge & _near_side(z, gap_m))
    out = np.zeros(d.shape, bool)
    out[y1:y2, x1:x2] = blob
    return out


def _near_side(z: np.ndarray, gap_m: float) -> np.ndarray:
    """Pixels that are the nearer one of some jump to a 4-neighbour."""
    near = np.zeros(z.shape, bool)
    with np.errstate(invalid="ignore"):
        dx = z[:, 1:] - z[:, :-1]
        dy = z[1:, :] - z[:-1, :]
        near[:, :-1] |= dx > gap_m
        near[:, 1:] |= -dx > gap_m
        near[:-1, :] |= dy > gap_m
        near[1:, :] |= -dy > gap_m
    return near


def grabcut_segment(
    image: np.ndarray,
    box: Sequence[float],
    *,
    iterations: int = 3,
    margin: float = 0.2,
) -> np.ndarray:
    """The object's mask inside ``box`` by GrabCut on a crop around it (RGB or BGR)."""
    img = np.asarray(image)
    if img.ndim != 3 or img.shape[2] != 3 or img.dtype != np.uint8:
        raise InputError(f"image must be (H, W, 3) uint8, got {img.dtype} {img.shape}")
    if int(iterations) < 1:
        raise InputError(f"iterations must be >= 1, got {iterations}")
    bx1, by1, bx2, by2 = _check_box(box, img.shape[:2])
    cx1, cy1, cx2, cy2 = crop_region((bx1, by1, bx2, by2), img.shape[:2], margin=margin)
    crop = np.ascontiguousarray(img[cy1:cy2, cx1:cx2])
    ch, cw = crop.shape[:2]
    # The rectangle must leave some background: shrink it by a pixel where it meets the crop.
    rx1, ry1 = max(bx1 - cx1, 1), max(by1 - cy1, 1)
    rx2, ry2 = min(bx2 - cx1, cw - 1), min(by2 - cy1, ch - 1)
    if rx2 - rx1 < 2 or ry2 - ry1 < 2:
        raise MaskRejectedError("box too small for GrabCut")
    gc = np.zeros((ch, cw), np.uint8)
    bgd, fgd = np.zeros((1, 65), np.float64), np.zeros((1, 65), np.float64)
    try:
        cv2.grabCut(
            crop, gc, (rx1, ry1, rx2 - rx1, ry2 - ry1), bgd, fgd, int(iterations),
            cv2.GC_INIT_WITH_RECT,
        )  # fmt: skip
    except cv2.error as exc:
        raise MaskRejectedError(f"GrabCut failed: {exc}") from exc
    fg = (gc == cv2.GC_FGD) | (gc == cv2.GC_PR_FGD)
    blob = _largest_blob(fg)
    if not blob.any():
        raise MaskRejectedError("GrabCut found no foreground in the box")
    out = np.zeros(img.shape[:2], bool)
    out[cy1:cy2, cx1:cx2] = blob
    return out


def fallback_segment(
    image: np.ndarray,
    box: Sequence[float],
    *,
    depth: np.ndarray | None = None,
    method: str = "auto",
    min_depth: float = 0.1,
    max_depth: float = 20.0,
) -> tuple[np.ndarray, str]:
    """(mask, method used). ``auto``: depth when there is depth, else (or when the depth
    gives nothing) GrabCut."""
    if method not in FALLBACKS:
        raise InputError(f"fallback method must be one of {FALLBACKS}, got {method!r}")
    if method in ("depth", "auto") and depth is not None:
        try:
            return depth_segment(depth, box, min_depth=min_depth, max_depth=max_depth), "depth"
        except MaskRejectedError:
            if method == "depth":
                raise
    elif method == "depth":
        raise InputError("the depth fallback segmenter needs a depth image")
    return grabcut_segment(image, box), "grabcut"
