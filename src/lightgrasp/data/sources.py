"""Datasets from several sources: rendered and real frames, trained together, scored apart.

A frame's source is its meta ``"source"`` (``real`` for imported frames,
:mod:`lightgrasp.data.annotations.todataset`; frames without the key were rendered).

- :func:`combined_data_yaml`: one Ultralytics ``data.yaml`` over the same label set of
  several dataset folders (``train`` / ``val`` / ``test`` lists of their image
  folders, absolute, since the file lives elsewhere), the folders again under
  ``lightgrasp_roots`` (Ultralytics ignores the key; :func:`data_roots` reads it). The
  class names must agree, in order.
- :func:`masks_by_source` / :func:`boxes_by_source`: the runtime mask IoU and box mAP
  of :mod:`lightgrasp.data.evaluate` on the frames of each source.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from lightgrasp.data.seeds import SPLITS
from lightgrasp.errors import InputError

RENDERED = "rendered"


def frame_source(meta: dict[str, Any]) -> str:
    return str(meta.get("source") or RENDERED)


def stems_by_source(data: Path, split: str, limit: int | None = None) -> dict[str, list[str]]:
    """Source -> the frame stems of ``split`` (sorted; the first ``limit`` frames)."""
    from lightgrasp.data.evaluate import frame_stems

    out: dict[str, list[str]] = {}
    for stem in frame_stems(data, split, limit):
        path = data / "meta" / split / f"{stem}.json"
        meta = json.loads(path.read_text(encoding="utf-8")) if path.is_file() else {}
        out.setdefault(frame_source(meta), []).append(stem)
    return dict(sorted(out.items()))


def _names(data_yaml: Path) -> tuple[str, ...]:
    import yaml

    doc = yaml.safe_load(data_yaml.read_text(encoding="utf-8")) or {}
    names = doc.get("names", {})
    if isinstance(names, dict):
        return tuple(str(names[k]) for k in sorted(names))
    return tuple(str(n) for n in names)


def combined_data_yaml(roots: Sequence[Path], label_set: str) -> str:
    """The ``data.yaml`` text over ``label_set`` of every dataset folder in ``roots``."""
    import yaml

    if len(roots) < 2:
        raise InputError("a combined data.yaml needs at least two dataset folders")
    yamls = [Path(r) / label_set / "data.yaml" for r in roots]
    for y in yamls:
        if not y.is_file():
            raise InputError(f"--data {y.parent.parent}: no {label_set}/data.yaml there")
    names = [_names(y) for y in yamls]
    if any(n != names[0] for n in names):
        raise InputError(f"the datasets' {label_set} classes differ (same names in the "
                         f"same order needed): {[len(n) for n in names]} classes")  # fmt: skip
    doc: dict[str, Any] = {}
    for split in SPLITS:
        dirs = [str((y.parent / "images" / split).resolve()) for y in yamls]
        dirs = [d for d in dirs if Path(d).is_dir()]
        if dirs:
            doc[split] = dirs
    for split in ("train", "val"):
        if split not in doc:
            raise InputError(f"none of the datasets has a {split} split")
    doc["nc"] = len(names[0])
    doc["names"] = dict(enumerate(names[0]))
    doc["lightgrasp_roots"] = [str(Path(r).resolve()) for r in roots]
    head = f"# lightgrasp {label_set}: {len(roots)} datasets trained together (docs/realdata.md)\n"
    return head + yaml.safe_dump(doc, sort_keys=False)


def data_roots(data_yaml: Path) -> list[Path]:
    """The dataset folders a ``data.yaml`` trains on: ``lightgrasp_roots``, or the
    folder above its label set."""
    import yaml

    doc = yaml.safe_load(data_yaml.read_text(encoding="utf-8")) or {}
    roots = doc.get("lightgrasp_roots")
    if isinstance(roots, list) and roots:
        return [Path(r) for r in roots]
    return [data_yaml.parent.parent]


def merged_summary(roots: Sequence[Path]) -> dict[str, Any]:
    """The dataset.json summaries of several folders as one: frames per split added up,
    the seeds joined (``real`` for an imported folder)."""
    from lightgrasp.data.layout import count_frames, read_summary

    frames = {s: 0 for s in SPLITS}
    seeds = []
    for root in roots:
        for split, n in count_frames(Path(root)).items():
            frames[split] += n
        seed = read_summary(Path(root)).get("seed")
        seeds.append("real" if seed is None else str(seed))
    return {"seed": " + ".join(seeds), "frames": frames, "image_format": "png", "config": None}


def masks_by_source(pipeline: Any, roots: Sequence[Path], split: str, prompt: str,
                    limit: int | None = None) -> dict[str, Any]:  # fmt: skip
    """Mask IoU summary per source, over every dataset folder (samples pooled)."""
    from lightgrasp.data.evaluate import evaluate_masks, summarise

    pooled: dict[str, list[Any]] = {}
    frames: dict[str, int] = {}
    for root in roots:
        for source, stems in stems_by_source(root, split, limit).items():
            _, samples = evaluate_masks(pipeline, root, split, prompt, stems=stems)
            pooled.setdefault(source, []).extend(samples)
            frames[source] = frames.get(source, 0) + len(stems)
    return {s: dict(summarise(v), frames=frames[s]) for s, v in pooled.items()}


def boxes_by_source(detector: Path, roots: Sequence[Path], split: str, *, threads: int = 2,
                    limit: int | None = None) -> dict[str, Any]:  # fmt: skip
    """Box mAP per source; a source found in two folders is scored per folder (mAP does
    not pool after the fact): keys ``source`` or ``source (folder)``."""
    from lightgrasp.data.evaluate import evaluate_boxes

    parts = [(root, src, stems) for root in roots
             for src, stems in stems_by_source(root, split, limit).items()]  # fmt: skip
    seen = [src for _, src, _ in parts]
    out = {}
    for root, src, stems in parts:
        key = src if seen.count(src) == 1 else f"{src} ({root.name})"
        out[key] = evaluate_boxes(detector, root, split, threads=threads, stems=stems)
    return out


def segmenter_pipeline(onnx: Path, model: str, threads: int) -> Any:
    """The exported class-agnostic segmenter as a promptable runtime pipeline."""
    from lightgrasp.perception.models.yolo import YoloSegmenter
    from lightgrasp.perception.pipeline import PerceptionPipeline
    from lightgrasp.perception.stages import CropPrompt, FullFramePrompt

    name = "two-stage-crop" if model == "seg-crops" else "two-stage-full"
    seg = YoloSegmenter(onnx, confidence=0.6, agnostic=True, threads=threads)
    masks = CropPrompt(seg) if model == "seg-crops" else FullFramePrompt(seg)
    return PerceptionPipeline(name, masks=masks, models={"segmenter": seg}, detect_role=None)


def per_source_accuracy(model: str, onnx: Path, data_yaml: Path, *, threads: int) -> dict[str, Any]:
    """The exported model's test-split accuracy per source (what the model card shows):
    box mAP for the detector, true-box mask IoU for the class-agnostic segmenters."""
    roots = [r for r in data_roots(data_yaml) if (r / "instances" / "test").is_dir()]
    if not roots or model not in ("det", "seg", "seg-crops", "seg-paper"):
        return {}
    if model == "det":
        boxes = boxes_by_source(onnx, roots, "test", threads=threads)
        keep = ("frames", "labels", "native", "two-scale")
        return {k: {p: v[p] for p in keep if p in v} for k, v in boxes.items()}
    return masks_by_source(segmenter_pipeline(onnx, model, threads), roots, "test", "gt")
