"""``lightgrasp sim render`` writes the camera images, depth, segmentation and overview."""

import argparse
import json

import cv2
import numpy as np
import pytest

from lightgrasp.cli import sim as sim_cli
from lightgrasp.errors import InputError


def _run(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="lightgrasp")
    sim_cli.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(argv)
    return args.func(args)


def test_render_writes_every_file(tmp_path, capsys) -> None:
    out = tmp_path / "render"
    assert _run(["sim", "render", "--level", "2", "--seed", "3", "--out", str(out)]) == 0
    names = {p.name for p in out.iterdir()}
    for side in ("left", "right"):
        assert {
            f"{side}_rgb.png",
            f"{side}_depth.png",
            f"{side}_depth.npy",
            f"{side}_seg.png",
        } <= names
    assert {"overview.png", "scene.json"} <= names
    rgb = cv2.imread(str(out / "left_rgb.png"))
    assert rgb.shape == (376, 672, 3)
    depth = np.load(out / "left_depth.npy")
    assert depth.dtype == np.float32 and np.isnan(depth).any() and np.nanmin(depth) >= 0.3
    seg = cv2.imread(str(out / "left_seg.png"))
    assert (seg.reshape(-1, 3).max(1) > 0).sum() > 100
    info = json.loads((out / "scene.json").read_text())
    assert info["level"] == 2 and len(info["items"]) == 5
    printed = capsys.readouterr().out
    assert "left: 672x376" in printed and "honey" in printed


def test_render_one_side_and_base_pose(tmp_path) -> None:
    out = tmp_path / "r"
    argv = [
        "sim",
        "render",
        "--level",
        "1",
        "--out",
        str(out),
        "--side",
        "right",
        "--base-x",
        "0.8",
        "--base-y",
        "0.1",
        "--items",
        "soup_can,cereal",
        "--noise",
    ]
    assert _run(argv) == 0
    names = {p.name for p in out.iterdir()}
    assert "right_rgb.png" in names and "left_rgb.png" not in names
    info = json.loads((out / "scene.json").read_text())
    assert info["base_pose"]["x"] == pytest.approx(0.8)
    assert [i["name"] for i in info["items"]] == ["soup_can", "cereal"]


def test_render_bad_item_is_an_input_error(tmp_path) -> None:
    with pytest.raises(InputError, match="unknown item"):
        _run(["sim", "render", "--out", str(tmp_path), "--items", "banana"])
