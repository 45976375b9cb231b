"""Export labels of a recording for CVAT / Label Studio; read back what the tool exported.

A recording is a replay folder (``lightgrasp hw record``); its images are the frames'
``*_rgb.png`` files, named as they are in every export. ``annotations/prelabels.json`` in the
recording (lightgrasp's COCO flavour: compressed RLE masks, model scores) holds the
pre-labels. :func:`export_labels` writes under ``out``:

| tool | format | files |
| --- | --- | --- |
| cvat | coco | ``annotations/instances_default.json`` (COCO 1.0), ``images/`` |
| cvat | yolo | Ultralytics YOLO Segmentation 1.0 tree, its ``annotations.zip``, images |
| labelstudio | coco | ``result.json`` (LS COCO), ``tasks.json``, ``labeling_config.xml``, images |
| labelstudio | yolo | ``classes.txt``, ``notes.json``, ``labels/``, ``tasks.json``, ``images/`` |

Label Studio imports pre-annotations only as its JSON tasks (``tasks.json``), so that
file is written with either format. :func:`read_labels` takes a COCO ``.json``, a Label
Studio tasks ``.json``, a YOLO folder or a zip of any of them, and tells which it was.
"""

from __future__ import annotations

import json
import shutil
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from lightgrasp.data.annotations.coco import from_coco, to_coco
from lightgrasp.data.annotations.labelstudio import from_tasks, labeling_config, to_tasks
from lightgrasp.data.annotations.model import AnnotatedImage, AnnotationSet
from lightgrasp.data.annotations.yolo import image_dir, read_yolo, write_yolo
from lightgrasp.errors import InputError
from lightgrasp.io import atomic_write_text

FORMATS = ("coco", "yolo")
TOOLS = ("cvat", "labelstudio")
PRELABELS = "annotations/prelabels.json"
"""Inside the recording: a subfolder, since the replay reader takes every top-level JSON."""


def recording_frames(folder: Path) -> dict[str, Any]:
    """RGB file name -> replay record of every frame of a recording (InputError: none)."""
    from lightgrasp.hardware.protocols import CameraUnavailableError
    from lightgrasp.hardware.replay import load_replay_records

    try:
        records = load_replay_records(folder)
    except CameraUnavailableError as exc:
        raise InputError(str(exc)) from None
    return {r.rgb_file: r for r in records}


def _image_sizes(frames: dict[str, Any]) -> dict[str, tuple[int, int]]:
    return {n: (r.intrinsics.width, r.intrinsics.height) for n, r in frames.items()}


def load_prelabels(folder: Path, classes: tuple[str, ...]) -> AnnotationSet:
    """The recording's pre-labels, or every frame with no labels when it has none."""
    path = folder / PRELABELS
    frames = recording_frames(folder)
    if path.is_file():
        return from_coco(_read_json(path))
    sizes = _image_sizes(frames)
    return AnnotationSet(tuple(AnnotatedImage(n, *sizes[n]) for n in sorted(sizes)), classes)


def write_prelabels(folder: Path, aset: AnnotationSet) -> Path:
    text = json.dumps(to_coco(aset, tool="lightgrasp"))
    return atomic_write_text(folder / PRELABELS, text + "\n")


def _copy_images(folder: Path, aset: AnnotationSet, dest: Path) -> None:
    dest.mkdir(parents=True, exist_ok=True)
    for img in aset.images:
        shutil.copyfile(folder / img.file_name, dest / img.file_name)


def _zip(root: Path, files: list[Path], dest: Path) -> Path:
    with zipfile.ZipFile(dest, "w", zipfile.ZIP_DEFLATED) as z:
        for f in files:
            z.write(f, f.relative_to(root).as_posix())
    return dest


def export_labels(
    folder: Path,
    aset: AnnotationSet,
    out: Path,
    *,
    fmt: str,
    tool: str,
    masks: str = "polygon",
    image_prefix: str | None = None,
) -> list[Path]:
    """Write ``aset`` for ``tool`` in ``fmt`` under ``out`` (table in the module
    docstring); returns the file to import into the tool first."""
    if fmt not in FORMATS or tool not in TOOLS:
        raise InputError(f"--format must be coco or yolo and --tool cvat or labelstudio, "
                         f"got {fmt!r} / {tool!r}")  # fmt: skip
    out.mkdir(parents=True, exist_ok=True)
    main: list[Path] = []
    if fmt == "coco":
        doc = to_coco(aset, tool=tool, masks=masks)
        name = "annotations/instances_default.json" if tool == "cvat" else "result.json"
        main.append(atomic_write_text(out / name, json.dumps(doc, indent=1) + "\n"))
        _copy_images(folder, aset, out / "images")
    else:
        files = write_yolo(aset, out, tool=tool)
        _copy_images(folder, aset, image_dir(out, tool))
        if tool == "cvat":
            main.append(_zip(out, files, out / "annotations.zip"))
        else:
            main += files
    if tool == "labelstudio":
        prefix = image_prefix if image_prefix is not None else "/data/local-files/?d="
        tasks = json.dumps(to_tasks(aset, image_prefix=prefix), indent=1)
        main.insert(0, atomic_write_text(out / "tasks.json", tasks + "\n"))
        atomic_write_text(out / "labeling_config.xml", labeling_config(aset.classes))
    return main


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(f"{path}: not readable JSON ({exc})") from None


@dataclass(frozen=True)
class ReadLabels:
    """What :func:`read_labels` found: the labels, the format, unannotated images."""

    labels: AnnotationSet
    kind: str
    skipped: tuple[str, ...] = ()


def _read_doc(doc: Any, sizes: dict[str, tuple[int, int]], use_predictions: bool,
              where: Path) -> ReadLabels:  # fmt: skip
    if isinstance(doc, list):
        aset, skipped = from_tasks(doc, sizes, use_predictions=use_predictions)
        return ReadLabels(aset, "labelstudio-json", tuple(skipped))
    if isinstance(doc, dict) and "images" in doc and "annotations" in doc:
        return ReadLabels(from_coco(doc), "coco")
    raise InputError(f"{where}: neither COCO instances nor Label Studio tasks")


def _read_dir(root: Path, sizes: dict[str, tuple[int, int]], use_predictions: bool) -> ReadLabels:
    cocos = sorted(root.glob("annotations/instances_*.json")) + sorted(root.glob("result.json"))
    if cocos:
        return _read_doc(_read_json(cocos[0]), sizes, use_predictions, cocos[0])
    stems = {Path(n).stem: (n, w, h) for n, (w, h) in sizes.items()}
    return ReadLabels(read_yolo(root, stems), "yolo")


def read_labels(path: Path, recording: Path, *, use_predictions: bool = False) -> ReadLabels:
    """Read a tool's export (COCO / Label Studio JSON, YOLO folder, or a zip of one)."""
    sizes = _image_sizes(recording_frames(recording))
    if not path.exists():
        raise InputError(f"{path} does not exist")
    if path.is_dir():
        return _read_dir(path, sizes, use_predictions)
    if zipfile.is_zipfile(path):
        with tempfile.TemporaryDirectory() as tmp:
            with zipfile.ZipFile(path) as z:
                if any(Path(n).is_absolute() or ".." in Path(n).parts for n in z.namelist()):
                    raise InputError(f"{path}: the zip holds paths outside itself")
                z.extractall(tmp)
            return _read_dir(Path(tmp), sizes, use_predictions)
    return _read_doc(_read_json(path), sizes, use_predictions, path)
