"""The pydantic config models: hardware and dataset errors name the key, models built in
code validate too, and they stay frozen and extendable with dataclasses.replace."""

from __future__ import annotations

import copy
import dataclasses
import math

import pytest

from lightgrasp.config.hardware import (
    default_hardware_config_path,
    hardware_config_from_dict,
    load_hardware_config,
)
from lightgrasp.config.loader import load_yaml
from lightgrasp.config.robot import EnvelopeConfig, load_robot_config
from lightgrasp.data.config import dataset_config_from_dict, default_dataset_config_path
from lightgrasp.errors import ConfigError


def _edit(base: dict, path: tuple, value: object) -> dict:
    data = copy.deepcopy(base)
    node = data
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    return data


@pytest.mark.parametrize(
    "path, value, match",
    [
        (("arm", "host"), "bad host", r"arm\.host: expected a host name"),
        (("arm", "ik"), "magic", r"arm\.ik: expected one of 'ours', 'controller' or 'both'"),
        (("gripper", "calibration", "pos_closed"), 0, r"calibration\.pos_closed: must be above"),
        (("gripper", "speed_mm_s"), 500.0, r"gripper\.speed_mm_s: value 500.0 is above"),
        (("base", "move_mission", "parameters", "z"), "z", r"parameters\.z: unknown key"),
        (("camera", "cam2flange"), [1, 2, 3], r"camera\.cam2flange: expected 6 values, got 3"),
        (("camera", "cam2flange"), "tool", r"cam2flange: expected 'robot' or a UR pose"),
        (("robot_config",), 3, r"robot_config: expected a file path"),
    ],
)
def test_bad_hardware_values_name_the_key(path: tuple, value: object, match: str) -> None:
    data = _edit(load_yaml(default_hardware_config_path()), path, value)
    with pytest.raises(ConfigError, match=match):
        hardware_config_from_dict(data, source="robot-real.yaml")


@pytest.mark.parametrize(
    "path, value, match",
    [
        (("scene", "row_items"), [5, 2], r"scene\.row_items: interval must be \[min, max\]"),
        (("scene", "row_items"), [1, 20], r"scene\.row_items\[1\]: value 20 is above the max"),
        (("views", "far", "target_m"), 0.1, r"views\.far\.target_m: unknown key"),
        (
            ("distractors", "distractor_ball", "mass_g"),
            -1,
            r"distractors\.distractor_ball\.mass_g: value",
        ),
        (("distractors",), {}, r"scene: distractor_prob > 0 needs at least one distractor"),
        (("image", "format"), "bmp", r"image\.format: expected one of 'png' or 'jpg'"),
    ],
)
def test_bad_dataset_values_name_the_key(path: tuple, value: object, match: str) -> None:
    data = _edit(load_yaml(default_dataset_config_path()), path, value)
    with pytest.raises(ConfigError, match=rf"^dataset\.yaml: {match}"):
        dataset_config_from_dict(data, source="dataset.yaml")


def test_hardware_paths_resolve_against_the_yaml_folder() -> None:
    hw = load_hardware_config()
    here = default_hardware_config_path().parent
    assert hw.robot_config == here / "robot.yaml" and hw.robot_config.is_absolute()
    assert hw.camera.cam2flange_pose is None and hw.gripper.speed_mm_s == 150.0
    assert hw.arm.ik_source == "ours" and math.isclose(hw.arm.ik_tolerance_rad, math.pi / 180)
    assert hw.dry_run_replay == hw.camera.replay_folder != ""


def test_models_built_in_code_validate_and_stay_frozen() -> None:
    env = EnvelopeConfig(x=(0.4, 0.75), y=(-0.3, 0.3), z=(-0.15, 0.6))
    with pytest.raises(ConfigError, match=r"EnvelopeConfig\.x: interval must be"):
        EnvelopeConfig(x=(0.8, 0.4), y=(0.0, 1.0), z=(0.0, 1.0))
    with pytest.raises(dataclasses.FrozenInstanceError):
        env.x = (0.0, 1.0)  # type: ignore[misc]
    speeds = load_robot_config().speeds
    assert dataclasses.replace(speeds, linear_m_s=0.1).linear_m_s == 0.1
    with pytest.raises(ConfigError, match=r"SpeedsConfig\.linear_m_s: value 9.0 is above"):
        dataclasses.replace(speeds, linear_m_s=9.0)
    gripper = load_hardware_config().gripper
    assert dataclasses.replace(gripper, timeout_s=0.3).timeout_s == 0.3
    with pytest.raises(ConfigError, match=r"RobotiqConfig\.unknown: unknown key"):
        type(gripper)(**dataclasses.asdict(gripper), unknown=1)


def test_item_keys_and_names_in_errors() -> None:
    from lightgrasp.config.items import default_items_path, item_catalogue_from_dict

    data = copy.deepcopy(load_yaml(default_items_path()))
    data["items"]["soap"]["colour"] = "red"
    with pytest.raises(ConfigError, match=r"items\.soap\.colour: unknown key") as exc:
        item_catalogue_from_dict(data)
    assert "'color'" in str(exc.value) and "'name'" not in str(exc.value)  # internal field
    data = copy.deepcopy(load_yaml(default_items_path()))
    data["items"]["bad-name"] = data["items"]["soap"]
    with pytest.raises(ConfigError, match=r"items\.bad-name: item names must be identifiers"):
        item_catalogue_from_dict(data)
