"""A contact sheet: a grid of dataset frames with their labels drawn (read back from the
files, so it shows what a trainer will see): polygon outlines (seg-items labels), boxes
and class names (det labels)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lightgrasp.data.labels import parse_label_file
from lightgrasp.data.seeds import parse_stem
from lightgrasp.errors import InputError

_PALETTE = np.array(
    [
        [230, 25, 75],
        [60, 180, 75],
        [255, 225, 25],
        [0, 130, 200],
        [245, 130, 48],
        [145, 30, 180],
        [70, 240, 240],
        [240, 50, 230],
        [210, 245, 60],
        [250, 190, 212],
        [0, 128, 128],
        [220, 190, 255],
        [170, 110, 40],
        [255, 250, 200],
        [128, 0, 0],
        [170, 255, 195],
    ],
    np.uint8,
)


def class_colour(class_id: int) -> tuple[int, int, int]:
    c = _PALETTE[class_id % len(_PALETTE)]
    return (int(c[0]), int(c[1]), int(c[2]))


def draw_labels(
    rgb: np.ndarray, det_text: str, seg_text: str, class_names: tuple[str, ...]
) -> np.ndarray:
    """RGB copy with the polygons, boxes and class names of one frame."""
    import cv2

    img = np.ascontiguousarray(rgb).copy()
    h, w = img.shape[:2]
    for cls, vals in parse_label_file(seg_text):
        pts = np.round(vals.reshape(-1, 2) * [w, h]).astype(np.int32)
        cv2.polylines(img, [pts], True, class_colour(cls), 1, cv2.LINE_AA)
    for cls, (cx, cy, bw, bh) in parse_label_file(det_text):
        x0, y0 = int(round((cx - bw / 2) * w)), int(round((cy - bh / 2) * h))
        x1, y1 = int(round((cx + bw / 2) * w)), int(round((cy + bh / 2) * h))
        colour = class_colour(cls)
        cv2.rectangle(img, (x0, y0), (x1, y1), colour, 1)
        name = class_names[cls] if 0 <= cls < len(class_names) else str(cls)
        cv2.putText(
            img,
            name,
            (x0, max(y0 - 3, 9)),
            cv2.FONT_HERSHEY_SIMPLEX,
            0.33,
            (0, 0, 0),
            2,
            cv2.LINE_AA,
        )
        cv2.putText(
            img, name, (x0, max(y0 - 3, 9)), cv2.FONT_HERSHEY_SIMPLEX, 0.33, colour, 1, cv2.LINE_AA
        )
    return img


def contact_sheet(
    root: Path,
    split: str,
    class_names: tuple[str, ...],
    *,
    columns: int = 4,
    rows: int = 3,
    thumb_width: int = 336,
) -> np.ndarray:
    """RGB grid of ``columns * rows`` frames of ``split`` (spread over the split), shrunk
    to ``thumb_width`` pixels, with their labels drawn."""
    import cv2

    files = sorted((root / "images" / split).glob(f"{split}_*.*"))
    files = [f for f in files if (root / "meta" / split / f"{f.stem}.json").is_file()]
    if not files:
        raise InputError(f"no frames of split {split!r} in {root}")
    # spread the picks over the split (neighbouring frames look alike)
    n = min(columns * rows, len(files))
    picks = [files[int(k * len(files) / n)] for k in range(n)]
    tiles = []
    for f in picks:
        parse_stem(f.stem)
        bgr = cv2.imread(str(f), cv2.IMREAD_COLOR)
        if bgr is None:
            raise InputError(f"cannot read {f}")
        det = (root / "det" / "labels" / split / f"{f.stem}.txt").read_text(encoding="utf-8")
        seg = (root / "seg-items" / "labels" / split / f"{f.stem}.txt").read_text(encoding="utf-8")
        th = int(round(bgr.shape[0] * thumb_width / bgr.shape[1]))
        small = cv2.resize(bgr[:, :, ::-1], (thumb_width, th), interpolation=cv2.INTER_AREA)
        tile = draw_labels(small, det, seg, class_names)
        cv2.putText(
            tile,
            f.stem,
            (4, th - 5),
            cv2.FONT_HERSHEY_SIMPLEX,
            0.4,
            (255, 255, 255),
            1,
            cv2.LINE_AA,
        )
        tiles.append(tile)
    blank = np.zeros_like(tiles[0])
    used = (len(tiles) + columns - 1) // columns
    tiles += [blank] * (used * columns - len(tiles))
    return np.vstack([np.hstack(tiles[r * columns : (r + 1) * columns]) for r in range(used)])


def write_contact_sheet(path: Path, sheet_rgb: np.ndarray) -> Path:
    import cv2

    from lightgrasp.io import atomic_write_bytes

    ok, buf = cv2.imencode(".png", np.ascontiguousarray(sheet_rgb[:, :, ::-1]))
    if not ok:
        raise InputError("could not encode the contact sheet")
    return atomic_write_bytes(path, buf.tobytes())
