"""The in-memory labels of a set of images, and mask <-> polygon / box helpers.

Pixel conventions (the same as the rendered dataset's, docs/dataset.md): a box is
``(x1, y1, x2, y2)`` in continuous pixel coordinates, the tight box of a mask being
``[x_min, x_max + 1] x [y_min, y_max + 1]``; polygon vertices are pixel indices
(column, row) of the mask's boundary pixels, so ``cv2.fillPoly`` gives the mask back.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

from lightgrasp.errors import InputError

Box = tuple[float, float, float, float]


@dataclass(frozen=True)
class Annotation:
    """One object: class ``name``, xyxy pixel ``box``, optional (H, W) bool ``mask``,
    ``score`` when a model proposed it (None: a person drew or accepted it)."""

    name: str
    box: Box
    mask: np.ndarray | None = field(default=None, compare=False, repr=False)
    score: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise InputError(f"an annotation needs a class name, got {self.name!r}")
        b = np.asarray(self.box, dtype=float)
        if b.shape != (4,) or not np.all(np.isfinite(b)) or b[2] <= b[0] or b[3] <= b[1]:
            raise InputError(f"box must be finite x1 < x2, y1 < y2 pixels, got {self.box!r}")
        object.__setattr__(self, "box", tuple(float(v) for v in b))
        if self.mask is not None:
            m = np.asarray(self.mask)
            if m.ndim != 2 or not m.any():
                raise InputError(f"{self.name}: a mask must be a non-empty (H, W) array")
            object.__setattr__(self, "mask", m.astype(bool, copy=False))


@dataclass(frozen=True)
class AnnotatedImage:
    """The labels of one image ``file_name`` (a name inside the recording folder)."""

    file_name: str
    width: int
    height: int
    annotations: tuple[Annotation, ...] = ()

    def __post_init__(self) -> None:
        if not self.file_name or "/" in self.file_name or "\\" in self.file_name:
            raise InputError(f"file_name must be a plain file name, got {self.file_name!r}")
        if not (int(self.width) > 0 and int(self.height) > 0):
            raise InputError(f"{self.file_name}: image size must be positive")
        object.__setattr__(self, "annotations", tuple(self.annotations))
        for a in self.annotations:
            if a.mask is not None and a.mask.shape != (self.height, self.width):
                raise InputError(
                    f"{self.file_name}: a {a.name} mask is {a.mask.shape}, the image "
                    f"{(self.height, self.width)}"
                )


@dataclass(frozen=True)
class AnnotationSet:
    """Images with their labels and the class names (their order gives the ids)."""

    images: tuple[AnnotatedImage, ...]
    classes: tuple[str, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "images", tuple(self.images))
        object.__setattr__(self, "classes", tuple(self.classes))
        if len(set(self.classes)) != len(self.classes):
            raise InputError(f"class names must be unique, got {self.classes}")
        names = [i.file_name for i in self.images]
        if len(set(names)) != len(names):
            raise InputError("an image appears twice in the annotation set")
        unknown = sorted({a.name for i in self.images for a in i.annotations} - set(self.classes))
        if unknown:
            raise InputError(f"annotations name classes not in the class list: {unknown}")

    def class_id(self, name: str) -> int:
        return self.classes.index(name)

    @property
    def objects(self) -> int:
        return sum(len(i.annotations) for i in self.images)


def mask_box(mask: np.ndarray) -> Box:
    """Tight xyxy box of a non-empty mask (continuous pixels)."""
    ys, xs = np.nonzero(mask)
    if not len(xs):
        raise InputError("the mask is empty")
    return (float(xs.min()), float(ys.min()), float(xs.max() + 1), float(ys.max() + 1))


def mask_polygons(mask: np.ndarray, *, largest_only: bool = False) -> list[np.ndarray]:
    """External boundary polygons (N, 2) x, y pixel indices of each component with at
    least 3 vertices, largest first (holes are not kept: use RLE for those)."""
    import cv2

    m = np.asarray(mask, bool).astype(np.uint8)
    contours, _ = cv2.findContours(m, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    polys = [c.reshape(-1, 2).astype(float) for c in contours if len(c) >= 3]
    polys.sort(key=lambda p: -float(cv2.contourArea(p.astype(np.float32))))
    if not polys:  # a one- or two-pixel sliver: its pixels' corners
        ys, xs = np.nonzero(m)
        if not len(xs):
            return []
        x0, y0, x1, y1 = xs.min(), ys.min(), xs.max(), ys.max()
        polys = [np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float)]
    return polys[:1] if largest_only else polys


def polygons_mask(
    polygons: Iterable[Sequence[float] | np.ndarray], height: int, width: int
) -> np.ndarray:
    """Fill pixel polygons (flat ``[x1, y1, ...]`` or (N, 2)) into an (H, W) bool mask."""
    import cv2

    out = np.zeros((height, width), np.uint8)
    pts = []
    for p in polygons:
        a = np.asarray(p, dtype=float).reshape(-1, 2)
        if len(a) < 3 or not np.all(np.isfinite(a)):
            raise InputError(f"a polygon needs at least 3 finite points, got {len(a)}")
        pts.append(np.round(a).astype(np.int32))
    cv2.fillPoly(out, pts, 1)
    return out.astype(bool)


def strip_upload_name(name: str) -> str:
    """The recording's file name inside a tool's image reference: the basename, without
    a URL query (``?d=dir/x.png``) and without Label Studio's upload prefix
    (``1a2b3c4d-x.png``)."""
    import re

    base = name.replace("\\", "/").split("?d=")[-1].rsplit("/", 1)[-1]
    return re.sub(r"^[0-9a-f]{8}-", "", base)
