"""The real-camera style randomisers (lightgrasp.data.style): deterministic per seed,
within their configured ranges, and the identity when off."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from lightgrasp.config.items import load_item_catalogue
from lightgrasp.data.config import load_dataset_config
from lightgrasp.data.style import (
    camera_before_noise,
    depth_holes,
    draw_camera,
    jpeg_roundtrip,
    kelvin_rgb,
    motion_kernel,
)

CONFIGS = Path(__file__).resolve().parents[2] / "configs"
DEFAULT = load_dataset_config()
DR = load_dataset_config(CONFIGS / "dataset-dr.yaml")
HELD = load_dataset_config(CONFIGS / "dataset-style-heldout.yaml")


def _image(seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    img = np.zeros((48, 64, 3), np.uint8)
    img[10:30, 20:40] = 220
    return np.clip(img + rng.integers(0, 30, img.shape), 0, 255).astype(np.uint8)


def _sensor(**kw):
    return dataclasses.replace(DEFAULT.sensor, **kw)


def test_default_camera_draw_is_the_identity() -> None:
    d = draw_camera(np.random.default_rng(5), DEFAULT.sensor)
    assert d.motion_px == 0.0 and d.exposure_gain == 1.0 and d.jpeg_quality == 0
    assert d.white_balance == (1.0, 1.0, 1.0)
    img = _image()
    assert camera_before_noise(img, d) is img
    assert jpeg_roundtrip(img, d.jpeg_quality) is img


def test_camera_draws_are_deterministic_and_within_range() -> None:
    cfg = HELD.sensor
    draws = [draw_camera(np.random.default_rng([s, 2]), cfg) for s in range(40)]
    assert draws[:5] == [draw_camera(np.random.default_rng([s, 2]), cfg) for s in range(5)]
    for d in draws:  # held-out: every effect always on
        assert cfg.motion_blur_px[0] <= d.motion_px <= cfg.motion_blur_px[1]
        lo, hi = (2.0**e for e in cfg.exposure_ev)
        assert lo - 1e-3 <= d.exposure_gain <= hi + 1e-3
        for g in (d.white_balance[0], d.white_balance[2]):
            assert cfg.white_balance[0] - 1e-4 <= abs(g - 1.0) <= cfg.white_balance[1] + 1e-4
        assert cfg.jpeg_quality[0] <= d.jpeg_quality <= cfg.jpeg_quality[1]
    assert len({d.white_balance[0] > 1 for d in draws}) == 2  # both signs
    dr = [draw_camera(np.random.default_rng([s, 2]), DR.sensor) for s in range(200)]
    frac = np.mean([d.motion_px > 0 for d in dr])
    assert abs(frac - DR.sensor.motion_blur_prob) < 0.1


def test_heldout_ranges_lie_outside_the_training_ranges() -> None:
    for train in (DEFAULT, DR):
        a, s = train.appearance, train.sensor
        assert HELD.appearance.light_kelvin[1] < a.light_kelvin[0]
        assert HELD.appearance.specular[0] > a.specular[1] or a.gloss_prob == 0
        assert HELD.sensor.noise_sigma[0] > s.noise_sigma[1]
        assert HELD.sensor.motion_blur_px[0] > s.motion_blur_px[1] or s.motion_blur_prob == 0
        assert HELD.sensor.exposure_ev[1] < s.exposure_ev[0]
        assert HELD.sensor.white_balance[0] > s.white_balance[1]
        assert HELD.sensor.jpeg_quality[1] < s.jpeg_quality[0] or s.jpeg_prob == 0
    assert HELD.appearance.shadow_prob == 1.0


def test_motion_kernel_is_a_normalised_line() -> None:
    k = motion_kernel(9.0, 0.0)
    assert k.shape == (9, 9) and abs(k.sum() - 1.0) < 1e-5
    assert k[4].sum() > 0.9  # horizontal: the middle row
    kv = motion_kernel(9.0, 90.0)
    assert kv[:, 4].sum() > 0.9
    img = np.zeros((21, 21, 3), np.uint8)
    img[10, 10] = 255
    blurred = camera_before_noise(img, draw_camera(np.random.default_rng(0), _sensor()))
    assert blurred is img
    d = dataclasses.replace(draw_camera(np.random.default_rng(0), _sensor()), motion_px=9.0)
    out = camera_before_noise(img, d)
    assert out[10, 10, 0] < 255 and np.count_nonzero(out[:, :, 0]) >= 5


def test_exposure_clips_and_white_balance_scales_channels() -> None:
    d0 = draw_camera(np.random.default_rng(0), _sensor())
    img = np.full((4, 4, 3), 200, np.uint8)
    over = camera_before_noise(img, dataclasses.replace(d0, exposure_gain=2.0))
    assert np.all(over == 255)  # saturated, not wrapped
    wb = camera_before_noise(img, dataclasses.replace(d0, white_balance=(0.5, 1.0, 1.1)))
    assert tuple(wb[0, 0]) == (100, 200, 220)


def test_jpeg_roundtrip_is_lossy_and_deterministic() -> None:
    img = _image()
    low = jpeg_roundtrip(img, 30)
    assert low.shape == img.shape and low.dtype == np.uint8
    assert np.array_equal(low, jpeg_roundtrip(img, 30))
    err = lambda q: np.abs(jpeg_roundtrip(img, q).astype(int) - img).mean()  # noqa: E731
    assert err(30) > err(95) > 0


def test_kelvin_rgb_is_white_at_6500_and_warm_below() -> None:
    assert np.allclose(kelvin_rgb(6500.0), 1.0)
    warm, cold = kelvin_rgb(3000.0), kelvin_rgb(10000.0)
    assert warm[0] >= warm[1] > warm[2] and cold[2] >= cold[1] > cold[0]


def test_depth_holes_on_dark_bright_and_edges() -> None:
    depth = np.full((20, 20), 1.0, np.float32)
    depth[:, 10] = np.nan  # an existing edge hole
    rgb = np.full((20, 20, 3), 128, np.uint8)
    rgb[:5] = 0  # dark rows
    rgb[15:] = 255  # saturated rows
    off = depth_holes(depth, rgb, np.random.default_rng(0), DEFAULT.sensor)
    assert np.array_equal(np.isnan(off), np.isnan(depth))  # off: unchanged
    cfg = _sensor(depth_edge_px=1, depth_dark_dropout=1.0, depth_bright_dropout=1.0)
    out = depth_holes(depth, rgb, np.random.default_rng(0), cfg)
    holes = np.isnan(out)
    assert holes[:5].all() and holes[15:].all() and holes[:, 9:12].all()
    assert not holes[5:15, :8].any()
    again = depth_holes(depth, rgb, np.random.default_rng(0), _sensor(depth_dark_dropout=0.5))
    assert np.array_equal(
        np.isnan(again),
        np.isnan(
            depth_holes(depth, rgb, np.random.default_rng(0), _sensor(depth_dark_dropout=0.5))
        ),
    )
    assert 0 < np.isnan(again[:5]).sum() < 100


@pytest.fixture(scope="module")
def renderer():
    from lightgrasp.config.robot import load_robot_config
    from lightgrasp.config.task import load_task_config
    from lightgrasp.config.world import load_world_config
    from lightgrasp.data.render import FrameRenderer

    with FrameRenderer(
        HELD,
        robot_cfg=load_robot_config(),
        world_cfg=load_world_config(),
        task_cfg=load_task_config(),
        catalogue=load_item_catalogue(),
    ) as r:
        yield r


def test_styled_frames_are_deterministic_and_reset_the_model(renderer) -> None:
    m = renderer.world.model
    spec0 = m.mat_specular.copy()
    a = renderer.render("test", 0, 7)
    b = renderer.render("test", 1, 7)
    again = renderer.render("test", 0, 7)
    assert np.array_equal(a.rgb, again.rgb) and a.meta["style"] == again.meta["style"]
    assert not np.array_equal(a.rgb, b.rgb)
    style = a.meta["style"]
    lo, hi = HELD.appearance.light_kelvin
    assert lo <= style["light_kelvin"] <= hi
    assert style["jpeg_quality"] > 0 and style["motion_blur_px"] > 0
    assert style["glossy_materials"] > 0
    renderer.style.reset()
    assert np.array_equal(m.mat_specular, spec0)


_XML = """<mujoco><asset>
<texture name="a" type="2d" builtin="checker" width="8" height="8"/>
<texture name="b" type="2d" builtin="flat" width="8" height="8" rgb1="1 0 0"/>
<texture name="f" type="2d" builtin="checker" width="8" height="8"/>
<material name="ma" texture="a"/><material name="mb" texture="b"/>
<material name="floor_mat" texture="f"/></asset>
<worldbody><light dir="0 0 -1" diffuse="0.5 0.5 0.5"/>
<geom name="floor" type="plane" size="1 1 0.1" material="floor_mat"/>
<geom name="ia" type="box" size="1 1 1" material="ma"/>
<geom name="ib" type="box" size="1 1 1" material="mb"/>
<geom name="d0" type="box" size="1 1 1"/><geom name="shelf_back" type="box" size="1 1 1"/>
</worldbody></mujoco>"""


def _style_state():
    import mujoco

    from lightgrasp.data.style import StyleState

    m = mujoco.MjModel.from_xml_string(_XML)
    state = StyleState(
        m,
        item_materials=[0, 1],
        floor_material=2,
        distractor_geoms={"d": np.array([3])},
        shelf_geoms=[4],
    )
    return m, state


def _arrays(m) -> list[np.ndarray]:
    return [
        a.copy()
        for a in (
            m.mat_specular,
            m.mat_shininess,
            m.mat_reflectance,
            m.mat_texid,
            m.geom_matid,
            m.light_diffuse,
        )
    ]


def test_style_state_off_is_identity_and_on_is_in_range() -> None:
    m, state = _style_state()
    before = _arrays(m)
    draw = state.apply(np.random.default_rng(1), DEFAULT.appearance)
    assert all(np.array_equal(a, b) for a, b in zip(before, _arrays(m), strict=True))
    assert (draw.glossy, draw.background, draw.distractor_labels) == (0, -1, 0)
    assert draw.shelf_material == -1
    on = dataclasses.replace(
        HELD.appearance,
        gloss_prob=1.0,
        background_prob=1.0,
        distractor_label_prob=1.0,
        shelf_texture_prob=1.0,
    )
    draw = state.apply(np.random.default_rng(1), on)
    assert draw.glossy == 2 and draw.distractor_labels == 1
    assert np.all((m.mat_specular[:2] >= on.specular[0]) & (m.mat_specular[:2] <= on.specular[1]))
    assert m.mat_texid[2, 1] in (0, 1) and m.geom_matid[3] in (0, 1) and m.geom_matid[4] in (0, 1)
    assert m.light_diffuse[0, 0] > m.light_diffuse[0, 2]  # warm light: less blue
    again = state.apply(np.random.default_rng(1), on)
    assert again == draw
    state.reset()  # the lights are AppearanceState's to reset (it runs first every frame)
    assert all(np.array_equal(a, b) for a, b in zip(before[:5], _arrays(m)[:5], strict=True))
