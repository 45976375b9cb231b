"""Several datasets trained together (a combined data.yaml) and frames grouped by source."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from lightgrasp.data.sources import combined_data_yaml, data_roots, stems_by_source
from lightgrasp.errors import InputError


def _dataset(root: Path, splits: tuple[str, ...], sources: dict[str, str | None]) -> Path:
    """A dataset folder with det/data.yaml, one image per stem and its meta source."""
    (root / "det").mkdir(parents=True)
    (root / "det" / "data.yaml").write_text("train: images/train\nnames:\n  0: a\n  1: b\n")
    for split in splits:
        (root / "det" / "images" / split).mkdir(parents=True)
    for stem, source in sources.items():
        split = stem.split("_")[0]
        (root / "images" / split).mkdir(parents=True, exist_ok=True)
        (root / "images" / split / f"{stem}.png").write_bytes(b"")
        (root / "meta" / split).mkdir(parents=True, exist_ok=True)
        meta = {} if source is None else {"source": source}
        (root / "meta" / split / f"{stem}.json").write_text(json.dumps(meta))
    return root


def test_combined_data_yaml_lists_every_dataset_split(tmp_path: Path) -> None:
    a = _dataset(tmp_path / "a", ("train", "val", "test"), {})
    b = _dataset(tmp_path / "b", ("train", "test"), {})
    doc = yaml.safe_load(combined_data_yaml([a, b], "det"))
    assert doc["train"] == [
        str((a / "det/images/train").resolve()),
        str((b / "det/images/train").resolve()),
    ]
    assert doc["val"] == [str((a / "det/images/val").resolve())]
    assert len(doc["test"]) == 2 and doc["names"] == {0: "a", 1: "b"} and doc["nc"] == 2
    path = tmp_path / "both.yaml"
    path.write_text(combined_data_yaml([a, b], "det"))
    assert data_roots(path) == [a.resolve(), b.resolve()]
    assert data_roots(a / "det" / "data.yaml") == [a]


def test_combined_data_yaml_refuses_mismatches(tmp_path: Path) -> None:
    a = _dataset(tmp_path / "a", ("train", "val"), {})
    b = _dataset(tmp_path / "b", ("train", "val"), {})
    (b / "det" / "data.yaml").write_text("names:\n  0: b\n  1: a\n")
    with pytest.raises(InputError, match="classes differ"):
        combined_data_yaml([a, b], "det")
    with pytest.raises(InputError, match="no seg/data.yaml"):
        combined_data_yaml([a, b], "seg")
    with pytest.raises(InputError, match="at least two"):
        combined_data_yaml([a], "det")


def test_frames_are_grouped_by_their_meta_source(tmp_path: Path) -> None:
    d = _dataset(tmp_path / "d", ("test",), {
        "test_0000000": None, "test_0000001": "rendered", "test_5000000": "real",
        "test_5000001": "real"})  # fmt: skip
    got = stems_by_source(d, "test")
    assert got == {"real": ["test_5000000", "test_5000001"],
                   "rendered": ["test_0000000", "test_0000001"]}  # fmt: skip
    assert stems_by_source(d, "test", limit=1) == {"rendered": ["test_0000000"]}
