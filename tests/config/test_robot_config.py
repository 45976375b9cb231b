"""configs/robot.yaml and configs/task.yaml: defaults load, bad values name the key."""

import copy
import math

import pytest
import yaml

from lightgrasp.config.loader import load_yaml
from lightgrasp.config.robot import (
    default_robot_config_path,
    load_robot_config,
    robot_config_from_dict,
)
from lightgrasp.config.task import default_task_config_path, load_task_config
from lightgrasp.errors import ConfigError


def test_default_robot_config_has_paper_values() -> None:
    cfg = load_robot_config()
    assert cfg.arm.dh_a[1] == -0.4784 and cfg.arm.dh_d[5] == 0.11655
    assert cfg.frames.mobile2arm_base_xyz == (0.085, 0.0, 0.31)
    assert cfg.frames.tool2camera_xyz == (0.0635, 0.13, 0.03)
    assert math.isclose(math.degrees(cfg.frames.camera_pitch), 25.0)
    assert cfg.envelope.x == (0.40, 0.75)
    assert cfg.gripper.stroke_mm == (0.0, 85.0) and cfg.gripper.default_force_n == 20.0
    assert cfg.speeds.linear_m_s == 0.25 and cfg.speeds.linear_acc_m_s2 == 0.5


def test_default_task_config_loads() -> None:
    cfg = load_task_config()
    assert cfg.perception.detector_confidence == 0.7
    assert cfg.perception.segmenter_confidence == 0.6
    assert load_yaml(default_task_config_path())


def _base() -> dict:
    return load_yaml(default_robot_config_path())


@pytest.mark.parametrize(
    "path, value, match",
    [
        (("arm", "dh", "a"), [0.0] * 5, r"arm\.dh\.a: expected 6 values"),
        (("arm", "dh", "d"), [0, 0, 0, 0, 0, "x"], r"arm\.dh\.d\[5\]: expected a number"),
        (("envelope", "x"), [0.8, 0.4], r"envelope\.x: interval"),
        (("gripper", "default_force_n"), 500.0, r"gripper\.default_force_n: value 500.0 is above"),
        (("speeds", "linear_m_s"), -1, r"speeds\.linear_m_s: value -1.0 is below"),
        (("camera", "width"), 67.5, r"camera\.width: expected an integer"),
        (("gripper", "colour"), "red", r"gripper\.colour: unknown key"),
        (("frames", "tool2camera", "pitch_deg"), float("nan"), r"pitch_deg: expected a finite"),
    ],
)
def test_bad_robot_values_name_the_key(path: tuple, value: object, match: str) -> None:
    data = copy.deepcopy(_base())
    node = data
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    with pytest.raises(ConfigError, match=match):
        robot_config_from_dict(data)


def test_missing_key_and_bad_file(tmp_path) -> None:
    data = _base()
    del data["speeds"]
    with pytest.raises(ConfigError, match="speeds: missing required key"):
        robot_config_from_dict(data)
    p = tmp_path / "bad.yaml"
    p.write_text("arm: [1, 2\n")
    with pytest.raises(ConfigError, match="invalid YAML"):
        load_robot_config(p)
    with pytest.raises(ConfigError, match="not found"):
        load_robot_config(tmp_path / "nope.yaml")
    p.write_text(yaml.safe_dump([1, 2]))
    with pytest.raises(ConfigError, match="top level must be a mapping"):
        load_robot_config(p)
