"""``lightgrasp dataset`` / ``lightgrasp train``: bad arguments exit 2, a missing train
extra exits 2 with the install hint."""

from __future__ import annotations

import sys

import pytest

from lightgrasp.cli.main import main


@pytest.mark.parametrize(
    "argv, message",
    [
        (["dataset", "--split", "train", "--num", "2"], "--out and --split are required"),
        (["dataset", "--out", "{tmp}", "--split", "train"], "--num is required"),
        (["dataset", "--out", "{tmp}", "--split", "train", "--num", "0"], "at least 1"),
        (
            ["dataset", "--out", "{tmp}", "--split", "val", "--num", "2", "--shard", "3/2"],
            "shard must be",
        ),
        (
            ["dataset", "--out", "{tmp}", "--split", "val", "--num", "2", "--shard", "x"],
            "--shard must look like",
        ),
        (["dataset", "--out", "{tmp}", "--split", "val", "--num", "2", "--seed", "-1"], "seed"),
        (
            ["dataset", "--out", "{tmp}", "--split", "val", "--num", "2", "--workers", "0"],
            "workers",
        ),
        (
            ["dataset", "--out", "{tmp}", "--split", "val", "--num", "2", "--imgsz", "big"],
            "--imgsz must be",
        ),
        (
            ["dataset", "--out", "{tmp}", "--split", "val", "--num", "2", "--num-val", "3"],
            "only go with --split all",
        ),
        (
            ["dataset", "--out", "{tmp}", "--split", "val", "--num", "2", "--config", "/nope.yaml"],
            "config file not found",
        ),
        (["dataset", "--out", "{file}", "--split", "val", "--num", "2"], "not a folder"),
        (["dataset", "merge", "{tmp}/dest", "{tmp}"], "not a lightgrasp dataset"),
        (["train", "--data", "/nope", "--model", "det", "--out", "models/x"], "does not exist"),
        (
            ["train", "--data", "{tmp}", "--model", "det", "--out", "models/x", "--imgsz", "100"],
            "multiple of 32",
        ),
        (
            [
                "train",
                "--data",
                "{tmp}",
                "--model",
                "det",
                "--out",
                "models/x",
                "--export-imgsz",
                "192",
            ],
            "HEIGHTxWIDTH",
        ),
    ],
)
def test_bad_arguments_exit_2(argv, message, tmp_path, capsys) -> None:
    f = tmp_path / "a_file"
    f.write_text("x")
    argv = [a.replace("{tmp}", str(tmp_path)).replace("{file}", str(f)) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


@pytest.mark.parametrize(
    "argv",
    [["dataset", "--split", "dev"], ["dataset", "--num", "x"], ["train", "--model", "cls"]],
)
def test_argparse_errors_exit_2(argv) -> None:
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2


def test_train_without_ultralytics_says_install_the_extra(tmp_path, monkeypatch, capsys) -> None:
    monkeypatch.setitem(sys.modules, "ultralytics", None)  # import raises ImportError
    (tmp_path / "det").mkdir()
    (tmp_path / "det" / "data.yaml").write_text("nc: 16\n")
    argv = ["train", "--data", str(tmp_path), "--model", "det", "--out", str(tmp_path / "m")]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "install the train extra" in err
    assert not (tmp_path / "m.onnx").exists()


def test_importing_the_commands_imports_no_training_stack() -> None:
    import subprocess

    code = (
        "import sys, lightgrasp.cli.main as m; m.build_parser(); "
        "import lightgrasp.data.training, lightgrasp.data.layout, lightgrasp.data.labels; "
        "bad = [k for k in ('torch', 'ultralytics') if k in sys.modules]; "
        "print(bad); sys.exit(1 if bad else 0)"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr


def test_dataset_cli_end_to_end(tmp_path, capsys) -> None:
    out = tmp_path / "ds"
    argv = [
        "dataset",
        "--out",
        str(out),
        "--split",
        "test",
        "--num",
        "2",
        "--shard",
        "2/2",
        "--quiet",
        "--imgsz",
        "336x188",
    ]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "1 frames rendered" in text and "contact sheet" in text
    import cv2

    img = cv2.imread(str(out / "images" / "test" / "test_0000001.png"))
    assert img.shape == (188, 336, 3)
    assert (out / "contact_sheet.png").is_file()
    assert main(["dataset", "merge", str(tmp_path / "all"), str(out)]) == 0
    assert "test 1 frames" in capsys.readouterr().out
