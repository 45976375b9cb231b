"""The dataset generator on a catalogue of mesh items: each textured mesh is one
instance in the instance map and one YOLO label of its class."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

pytest.importorskip("trimesh")

from lightgrasp.config.items import load_item_catalogue  # noqa: E402
from lightgrasp.data.generate import GenerateOptions, generate  # noqa: E402
from lightgrasp.data.labels import parse_label_file  # noqa: E402
from lightgrasp.data.layout import label_path  # noqa: E402

MESH_ITEMS = Path(__file__).resolve().parents[2] / "configs" / "mesh-items.yaml"


def test_mesh_items_are_instances_and_labels(tmp_path, monkeypatch):
    monkeypatch.setenv("LIGHTGRASP_CACHE", str(tmp_path / "cache"))
    out = tmp_path / "ds"
    opts = GenerateOptions(out=out, split="train", num=2, seed=5, items_config=str(MESH_ITEMS))
    generate(opts, show_progress=False)
    n_mesh = len(load_item_catalogue(MESH_ITEMS).names())
    seen = set()
    for i in range(2):
        inst = cv2.imread(str(out / "instances" / "train" / f"train_{i:07d}.png"), -1)
        det = parse_label_file(label_path(out, "det", "train", i).read_text())
        assert len(det) == len(np.unique(inst[(inst > 0) & (inst < 255)])) > 0  # 255: unlabelled
        for j, (c, _box) in enumerate(det, 1):
            assert np.count_nonzero(inst == j) > 30
            if c < n_mesh:  # the mesh items come first; distractors after them
                seen.add(c)
    assert seen, "no mesh item labelled in two frames"
