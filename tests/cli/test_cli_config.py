"""``lightgrasp config schema`` / ``check``: up-to-date schemas, exit 2 naming the key."""

from __future__ import annotations

from pathlib import Path

import pytest

from lightgrasp.cli.main import main

ROOT = Path(__file__).resolve().parents[2]


def test_schema_check_passes_on_the_committed_schemas(capsys) -> None:
    assert main(["config", "schema", "--check"]) == 0
    assert "up to date" in capsys.readouterr().out


def test_schema_writes_and_detects_stale_files(tmp_path: Path, capsys) -> None:
    assert main(["config", "schema", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "robot.json").is_file()
    (tmp_path / "task.json").write_text("{}\n")
    assert main(["config", "schema", "--out", str(tmp_path), "--check"]) == 1
    assert "stale:" in capsys.readouterr().out


@pytest.mark.parametrize("name", ["robot", "task", "world", "items", "robot-real", "dataset"])
def test_check_accepts_the_shipped_configs(name: str, capsys) -> None:
    assert main(["config", "check", str(ROOT / "configs" / f"{name}.yaml")]) == 0
    assert f"({name})" in capsys.readouterr().out


def test_check_rejects_a_bad_value_in_one_line(tmp_path: Path, capsys) -> None:
    text = (ROOT / "configs" / "task.yaml").read_text(encoding="utf-8")
    bad = tmp_path / "task.yaml"
    bad.write_text(text.replace("detector_confidence: 0.7", "detector_confidence: 1.7"))
    assert main(["config", "check", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0
    assert f"{bad}: perception.detector_confidence: value 1.7 is above the maximum 1.0" in err


def test_check_needs_a_kind_for_other_names(tmp_path: Path, capsys) -> None:
    f = tmp_path / "site.yaml"
    f.write_text((ROOT / "configs" / "world.yaml").read_text(encoding="utf-8"))
    assert main(["config", "check", str(f)]) == 2
    assert "--kind" in capsys.readouterr().err
    assert main(["config", "check", str(f), "--kind", "world"]) == 0
