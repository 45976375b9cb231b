"""docs/schemas/*.json are the models' schemas; the shipped YAMLs point at them and pass."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest

from lightgrasp.cli.config import KINDS, SCHEMA_DIR, schema_texts
from lightgrasp.config.loader import load_yaml
from lightgrasp.config.robot import robot_config_from_dict
from lightgrasp.errors import ConfigError

ROOT = Path(__file__).resolve().parents[2]


def test_committed_schemas_equal_the_generated_ones() -> None:
    texts = schema_texts()
    assert sorted(texts) == sorted(f"{k}.json" for k in KINDS)
    for name, text in texts.items():
        committed = SCHEMA_DIR / name
        assert committed.is_file(), f"run `lightgrasp config schema`: {name} is missing"
        assert committed.read_text(encoding="utf-8") == text, (
            f"{name} is stale: run `lightgrasp config schema`"
        )


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_each_config_names_its_schema_in_its_first_line(kind: str) -> None:
    path = ROOT / "configs" / f"{kind}.yaml"
    first = path.read_text(encoding="utf-8").splitlines()[0]
    assert first == f"# yaml-language-server: $schema=../docs/schemas/{kind}.json"
    assert (path.parent / first.split("=", 1)[1]).resolve() == (SCHEMA_DIR / f"{kind}.json")


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_shipped_configs_pass_their_schema(kind: str) -> None:
    jsonschema = pytest.importorskip("jsonschema")
    schema = json.loads((SCHEMA_DIR / f"{kind}.json").read_text(encoding="utf-8"))
    data = load_yaml(ROOT / "configs" / f"{kind}.yaml")
    errors = [e.message for e in jsonschema.Draft202012Validator(schema).iter_errors(data)]
    assert errors == []


@pytest.mark.parametrize(
    "section, key, value",
    [
        ("speeds", "linear_m_s", 9.0),  # above the maximum
        ("camera", "width", 67.5),  # not an integer
        ("gripper", "colour", "red"),  # unknown key
        ("envelope", "x", [0.4]),  # too short
    ],
)
def test_schema_and_model_reject_the_same_bad_values(section: str, key: str, value) -> None:
    jsonschema = pytest.importorskip("jsonschema")
    schema = json.loads((SCHEMA_DIR / "robot.json").read_text(encoding="utf-8"))
    data = copy.deepcopy(load_yaml(ROOT / "configs" / "robot.yaml"))
    data[section][key] = value
    assert list(jsonschema.Draft202012Validator(schema).iter_errors(data))
    with pytest.raises(ConfigError, match=rf"{section}\.{key}"):
        robot_config_from_dict(data)
