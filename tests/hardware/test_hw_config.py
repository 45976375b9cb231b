"""The hardware YAML: the shipped file loads, paths resolve, bad values name the key."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import pytest
import yaml

from lightgrasp.config.hardware import (
    default_hardware_config_path,
    hardware_config_from_dict,
    load_hardware_config,
)
from lightgrasp.errors import ConfigError

SHIPPED = yaml.safe_load(default_hardware_config_path().read_text())


def test_shipped_config_loads() -> None:
    hw = load_hardware_config()
    assert hw.arm.ik_source == "ours" and hw.gripper.port == 63352
    assert hw.robot_config.name == "robot.yaml" and hw.robot_config.is_file()
    assert Path(hw.dry_run_replay).is_dir()
    assert hw.base.base_url == "http://192.168.12.20:80/api/v2.0.0/"
    assert hw.base.goal_tolerance_rad == pytest.approx(math.radians(3.0))
    assert "password" not in repr(hw.base).replace("password_env", "")


def test_password_from_env(monkeypatch: pytest.MonkeyPatch) -> None:
    hw = load_hardware_config()
    monkeypatch.delenv("MIR_PASSWORD", raising=False)
    assert hw.base.resolve_password() is None
    monkeypatch.setenv("MIR_PASSWORD", "pw")
    assert hw.base.resolve_password() == "pw"


@pytest.mark.parametrize(
    ("path", "value", "message"),
    [
        (("arm", "ik"), "theirs", "arm.ik: expected one of"),
        (("arm", "speed"), 1, "arm.speed: unknown key"),
        (("gripper", "port"), 70000, "gripper.port: value 70000 is above"),
        (("gripper", "calibration", "pos_closed"), 0, "gripper.calibration.pos_closed: must be"),
        (("base", "host"), "http://x", "base.host: expected a host name"),
        (("base", "orientation_units"), "grad", "base.orientation_units"),
        (("camera", "type"), "kinect", "camera.type: expected one of"),
        (("camera", "cam2flange"), [0, 0, 0], "camera.cam2flange: expected 6 values"),
        (("perception", "kind"), "oracle", "perception.kind: expected one of"),
    ],
)
def test_bad_values_name_the_key(path: tuple[str, ...], value: object, message: str) -> None:
    data = copy.deepcopy(SHIPPED)
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    with pytest.raises(ConfigError, match=message):
        hardware_config_from_dict(data, source="t.yaml", base_dir=Path("/x"))


def test_replay_camera_needs_a_folder() -> None:
    data = copy.deepcopy(SHIPPED)
    data["camera"] = {"type": "replay"}
    with pytest.raises(ConfigError, match="camera.replay: folder: required"):
        hardware_config_from_dict(data, source="t.yaml")
