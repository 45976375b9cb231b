"""``lightgrasp pose`` on the committed sample frame (samples/make_sample.py), through its
own argparse parser, and its one-line errors for bad input."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from lightgrasp.cli import pose
from lightgrasp.errors import InputError, LightgraspError

SAMPLES = Path(__file__).resolve().parents[2] / "samples"
CAMERA = json.loads((SAMPLES / "shelf_camera.json").read_text())
INTR = ",".join(str(CAMERA["intrinsics"][k]) for k in ("fx", "fy", "cx", "cy"))
CPOSE = ",".join(str(v) for v in CAMERA["cam2base_pose"])


def _s(name: str) -> str:
    return str(SAMPLES / name)


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    """Parse and run like ``lightgrasp.cli.main.main`` (errors -> one line, exit 2)."""
    parser = argparse.ArgumentParser(prog="lightgrasp")
    pose.register(parser.add_subparsers(dest="command"))
    try:
        args = parser.parse_args(["pose", *argv])
        code = int(args.func(args) or 0)
    except SystemExit as exc:
        code = int(exc.code or 0)
    except LightgraspError as exc:
        print(f"lightgrasp pose: error: {exc}", file=sys.stderr)
        code = 2
    out, err = capsys.readouterr()
    return code, out, err


def _full(item: str) -> list[str]:
    return [
        "--mask",
        _s(f"shelf_{item}_mask.png"),
        "--image",
        _s("shelf_rgb.png"),
        "--depth",
        _s("shelf_depth.npy"),
        "--camera",
        _s("shelf_camera.json"),
        "--obstacles",
        _s(f"shelf_{item}_obstacles.png"),
    ]


def test_register_sets_run() -> None:
    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers(dest="command")
    pose.register(sub)
    assert "pose" in sub.choices
    args = parser.parse_args(["pose", "--mask", "m.png"])
    assert args.func is pose.run


def test_help(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = _run(["--help"], capsys)
    assert code == 0
    for flag in (
        "--mask",
        "--image",
        "--depth",
        "--intrinsics",
        "--camera-pose",
        "--json",
        "--annotate",
        "--obstacles",
    ):
        assert flag in out


def test_mask_only_prints_the_pose(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = _run(["--mask", _s("shelf_can_mask.png")], capsys)
    assert code == 0
    assert out.startswith("pose: centroid (336.0,") and "angle -90.00 deg" in out
    assert "grasp" not in out


@pytest.mark.parametrize(
    ("item", "strategy", "posture"),
    [
        ("can", "centroid", "upright"),
        ("jug", "shifted_along_axis", "upright"),
        ("soap", "centroid", "lying"),
    ],
)
def test_sample_items_json(
    item: str, strategy: str, posture: str, capsys: pytest.CaptureFixture[str]
) -> None:
    code, out, _ = _run([*_full(item), "--json"], capsys)
    assert code == 0
    data = json.loads(out)
    assert set(data) >= {"pose", "posture", "grasp"}
    g = data["grasp"]
    assert g["strategy"] == strategy and g["posture"] == posture
    assert data["posture"]["posture"] == posture and data["posture"]["method"] == "depth"
    assert len(g["command"]) == 6 and all(np.isfinite(g["command"]))
    assert g["object_width_m"] <= 0.065
    assert -90.0 <= data["pose"]["angle_deg"] < 90.0


def test_flags_equal_the_camera_file(capsys: pytest.CaptureFixture[str]) -> None:
    base = ["--mask", _s("shelf_can_mask.png"), "--depth", _s("shelf_depth.npy"), "--json"]
    _, a, _ = _run([*base, "--camera", _s("shelf_camera.json")], capsys)
    _, b, _ = _run([*base, "--intrinsics", INTR, "--camera-pose", CPOSE], capsys)
    ga, gb = json.loads(a)["grasp"], json.loads(b)["grasp"]
    np.testing.assert_allclose(ga["command"], gb["command"], atol=1e-4)


def test_text_output_and_annotation(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out_png = tmp_path / "ann" / "jug.png"
    code, out, _ = _run([*_full("jug"), "--annotate", str(out_png)], capsys)
    assert code == 0
    assert "posture: upright" in out and "grasp: shifted_along_axis" in out
    assert "command [X, Y, Z, rx, ry, rz]" in out and "rejected:" in out
    img = cv2.imread(str(out_png))
    assert img is not None and img.shape == (376, 672, 3)
    assert np.any(np.all(img == (255, 0, 0), axis=2))  # blue centroid


def test_annotation_without_image(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out_png = tmp_path / "mask_only.png"
    code, _, _ = _run(["--mask", _s("shelf_soap_mask.png"), "--annotate", str(out_png)], capsys)
    assert code == 0 and cv2.imread(str(out_png)) is not None


def test_forced_posture_and_paper_method(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = _run([*_full("can"), "--posture", "lying", "--json"], capsys)
    assert code == 0 and json.loads(out)["grasp"]["posture"] == "lying"
    code, out, _ = _run([*_full("can"), "--posture-method", "paper", "--json"], capsys)
    assert code == 0 and json.loads(out)["posture"]["method"] == "paper"


def test_no_feasible_grasp_exits_1(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # A patch of the bare shelf board: flat, nothing to pinch.
    m = np.zeros((376, 672), np.uint8)
    m[250:300, 20:180] = 255
    cv2.imwrite(str(tmp_path / "board.png"), m)
    argv = [
        "--mask",
        str(tmp_path / "board.png"),
        "--depth",
        _s("shelf_depth.npy"),
        "--camera",
        _s("shelf_camera.json"),
        "--json",
    ]
    code, out, _ = _run(argv, capsys)
    assert code == 1
    data = json.loads(out)
    assert data["grasp"] is None and "flat" in data["no_grasp"]
    assert data["posture"]["posture"] == "lying"
    code, out, _ = _run(argv[:-1], capsys)
    assert code == 1 and "grasp: none:" in out


def _write(tmp_path: Path, name: str, data: bytes | np.ndarray) -> str:
    p = tmp_path / name
    if isinstance(data, np.ndarray):
        if name.endswith(".npy"):
            np.save(p, data)
        else:
            cv2.imwrite(str(p), data)
    else:
        p.write_bytes(data)
    return str(p)


def test_bad_inputs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    mask = _s("shelf_can_mask.png")
    depth = _s("shelf_depth.npy")
    cam = ["--camera", _s("shelf_camera.json")]
    colour = np.zeros((376, 672, 3), np.uint8)
    colour[10:20, 10:20] = (0, 0, 255)
    cases = [
        (["--mask", str(tmp_path / "nope.png")], "mask file not found"),
        (["--mask", _write(tmp_path, "junk.png", b"not a png")], "cannot read mask"),
        (["--mask", _write(tmp_path, "colour.png", colour)], "single-channel"),
        (
            [
                "--mask",
                _write(tmp_path, "soft.png", np.arange(256, dtype=np.uint8)[None].repeat(10, 0)),
            ],
            "not binary",
        ),
        (["--mask", _write(tmp_path, "empty.png", np.zeros((376, 672), np.uint8))], "empty"),
        (["--mask", mask, "--image", _write(tmp_path, "small.png", colour[:100])], "mask is"),
        (["--mask", mask, "--depth", depth], "--depth needs --intrinsics"),
        (["--mask", mask, "--intrinsics", INTR], "need --depth"),
        (
            ["--mask", mask, "--depth", depth, "--intrinsics", "1,2,3", "--camera-pose", CPOSE],
            "--intrinsics must be 4",
        ),
        (
            ["--mask", mask, "--depth", depth, "--intrinsics", INTR, "--camera-pose", "a,b"],
            "--camera-pose must be 6",
        ),
        (
            ["--mask", mask, "--depth", depth, "--intrinsics", "0,1,2,3", "--camera-pose", CPOSE],
            "fx, fy must be > 0",
        ),
        (
            ["--mask", mask, "--depth", _write(tmp_path, "d.npy", np.zeros((5, 5))), *cam],
            "has shape",
        ),
        (
            ["--mask", mask, "--depth", _write(tmp_path, "junk.npy", b"garbage"), *cam],
            "cannot read depth",
        ),
        (
            [
                "--mask",
                mask,
                "--depth",
                _write(tmp_path, "nan.npy", np.full((376, 672), np.nan)),
                *cam,
            ],
            "depth",
        ),
        (
            ["--mask", mask, "--depth", depth, "--camera", _write(tmp_path, "c.json", b"{}")],
            "camera file",
        ),
        (["--mask", mask, "--annotate", str(tmp_path / "x.gif")], "--annotate must end"),
        (["--mask", mask, "--enhanced-distance", "-3"], "--enhanced-distance"),
    ]
    for argv, match in cases:
        code, out, err = _run(argv, capsys)
        assert code == 2, (argv, out, err)
        assert match in err, (match, err)
        assert len(err.strip().splitlines()) == 1


def test_errors_are_input_errors(tmp_path: Path) -> None:
    with pytest.raises(InputError):
        pose.read_mask(str(tmp_path / "missing.png"))
    with pytest.raises(InputError):
        pose.parse_numbers("1,2,nan,4", 4, "--intrinsics")


def test_through_the_main_registry(capsys: pytest.CaptureFixture[str]) -> None:
    main = pytest.importorskip("lightgrasp.cli.main")
    try:
        main.build_parser()
    except ImportError as exc:  # another command's module is not written yet
        pytest.skip(f"CLI registry incomplete: {exc}")
    code = main.main(["pose", "--mask", str(SAMPLES / "nope.png")])
    _, err = capsys.readouterr()
    assert code == 2 and err.startswith("lightgrasp pose: error: mask file not found")
