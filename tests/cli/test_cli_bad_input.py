"""Bad input anywhere a user can give it: one clear line on stderr and exit code 2,
never a traceback (issue 5's table)."""

from __future__ import annotations

import numpy as np
import pytest

from lightgrasp.cli.main import main

SAMPLES = "samples"


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    import cv2

    d = tmp_path_factory.mktemp("bad")
    (d / "corrupt.png").write_bytes(b"\x89PNG definitely not an image")
    mask = np.zeros((376, 672), np.uint8)
    mask[150:250, 300:360] = 255
    cv2.imwrite(str(d / "mask.png"), mask)
    cv2.imwrite(str(d / "mask_small.png"), mask[:100, :100])
    np.save(d / "depth_wrong.npy", np.zeros((10, 10)))
    np.save(d / "depth_nan.npy", np.full((376, 672), np.nan))
    np.save(d / "depth_neg.npy", -np.ones((376, 672)))
    (d / "depth_text.npy").write_text("not numpy")
    (d / "bad.yaml").write_text("arm: [1, 2\n")
    (d / "wrongkey.yaml").write_text("name: x\n")
    (d / "list.yaml").write_text("- 1\n- 2\n")
    return d


CASES = [
    # bench
    (["bench", "--level", "7"], "--level must be"),
    (["bench", "--trials", "-1"], "--trials must be"),
    (["bench", "--seed", "-3"], "--seed must be"),
    (["bench", "--items", "caviar"], "unknown item 'caviar'"),
    (["bench", "--perception", "model"], "no perception model"),
    (["bench", "--config", "{d}/bad.yaml"], "invalid YAML"),
    (["bench", "--config", "{d}/missing.yaml"], "config file not found"),
    (["bench", "--task-config", "{d}/list.yaml"], "top level must be a mapping"),
    (["bench", "--world", "{d}/wrongkey.yaml"], "missing required key"),
    (["bench", "--catalogue", "{d}/wrongkey.yaml"], ""),
    (["bench", "--faults", "meteor"], "unknown fault"),
    # pose: images, masks, depth
    (["pose", "--mask", "{d}/corrupt.png"], "cannot read mask image"),
    (["pose", "--mask", "{d}/nope.png"], "mask file not found"),
    (["pose", "--mask", "{d}/mask_small.png", "--image", f"{SAMPLES}/shelf_rgb.png"], "mask is"),
    (
        [
            "pose",
            "--mask",
            "{d}/mask.png",
            "--depth",
            "{d}/depth_wrong.npy",
            "--camera",
            f"{SAMPLES}/shelf_camera.json",
        ],
        "has shape (10, 10)",
    ),
    (
        [
            "pose",
            "--mask",
            "{d}/mask.png",
            "--depth",
            "{d}/depth_nan.npy",
            "--camera",
            f"{SAMPLES}/shelf_camera.json",
        ],
        "valid depth",
    ),
    (
        [
            "pose",
            "--mask",
            "{d}/mask.png",
            "--depth",
            "{d}/depth_neg.npy",
            "--camera",
            f"{SAMPLES}/shelf_camera.json",
        ],
        "valid depth",
    ),
    (
        [
            "pose",
            "--mask",
            "{d}/mask.png",
            "--depth",
            "{d}/depth_text.npy",
            "--camera",
            f"{SAMPLES}/shelf_camera.json",
        ],
        "depth",
    ),
    (["pose", "--mask", "{d}/mask.png", "--intrinsics", "1,2"], "need --depth"),
    # kinematics
    (["fk", "1", "2", "3"], ""),
    (["fk", "0", "0", "0", "0", "0", "nan"], ""),
    (["ik", "3", "0", "0", "0", "0", "0"], "no IK solution"),
    # simulation
    (["sim", "render", "--level", "9", "--out", "{d}/r"], "level"),
    (["sim", "render", "--level", "1", "--items", "caviar", "--out", "{d}/r"], "caviar"),
    # no command at all
    ([], ""),
]


@pytest.mark.parametrize("argv, match", CASES, ids=[" ".join(c[0][:3]) for c in CASES])
def test_bad_input_exits_2_with_one_line(argv, match, files, capsys, monkeypatch) -> None:
    monkeypatch.setenv("LIGHTGRASP_MODELS", str(files / "no-models"))
    args = [a.replace("{d}", str(files)) for a in argv]
    if args and args[0] == "bench":
        args += ["--out", str(files / "out"), "--no-progress"]
    try:
        rc = main(args)
    except SystemExit as exc:  # argparse's own usage errors
        rc = exc.code
    captured = capsys.readouterr()
    assert rc == 2, (captured.out, captured.err)
    assert "Traceback" not in captured.err
    if match:
        assert match in captured.err
        lines = [ln for ln in captured.err.splitlines() if ln.startswith("lightgrasp")]
        assert len(lines) == 1, captured.err
