"""The pipeline registry (lightgrasp.pipelines): the shipped specs agree with what their
builders build, bad specs raise typed errors, the docs table is the registry's, and the
"how to add a pipeline" recipe of docs/DESIGN.md works: this module registers a toy
pipeline (its own mask stage and builder, the tiny detector fixture) and runs it through
the CLI, the task config and the model perceiver."""

from __future__ import annotations

import json
import shutil
from collections.abc import Iterator, Mapping
from pathlib import Path

import numpy as np
import pytest
import yaml

from lightgrasp.cli.main import build_parser, main
from lightgrasp.config.task import default_task_config_path, task_config_from_dict
from lightgrasp.errors import InputError
from lightgrasp.perception.builders import assemble, model_path, open_detector
from lightgrasp.perception.detections import Detections, box_mask, box_pixels
from lightgrasp.perception.models.files import MODEL_FILES, model_paths
from lightgrasp.perception.models.prompt import box_obstacles
from lightgrasp.perception.pipeline import PerceptionPipeline, PipelineConfig, load_builder
from lightgrasp.perception.stages import MaskProposal, StageClock
from lightgrasp.pipelines import (
    PIPELINES,
    ModelRole,
    PipelineSpec,
    check_pipeline,
    markdown_table,
    model_file_name,
    register_pipeline,
)
from lightgrasp.task.model_perceiver import ModelPerceiver

ROOT = Path(__file__).resolve().parents[2]
FIX = ROOT / "tests" / "fixtures"
IMAGE = str(ROOT / "samples" / "shelf_rgb.png")
RGB = np.random.default_rng(0).integers(0, 255, (376, 672, 3), dtype=np.uint8)


# ------------------------------------------------------------ the recipe, step by step
class BoxMask:
    """Step 1, the mask stage: the toy's mask is the detection box itself, filled."""

    promptable = True

    def propose(
        self,
        image: np.ndarray,
        dets: Detections,
        target: int,
        depth: np.ndarray | None,
        clk: StageClock,
    ) -> MaskProposal:
        shape = (int(image.shape[0]), int(image.shape[1]))
        mask = box_mask(dets.xyxy[target], shape)
        return MaskProposal("box", mask, box_obstacles(dets, target, shape, depth=depth))


def build_toy_box(paths: Mapping[str, Path], cfg: PipelineConfig) -> PerceptionPipeline:
    """Step 2, the builder: open the models with the configured thresholds, assemble."""
    det, zoom = open_detector(model_path(paths, "detector", cfg), cfg)
    return assemble(cfg, BoxMask(), {"detector": det}, detector_zoom=zoom)


# Step 3, the spec: name, one line, the roles and their files, the builder's import path.
TOY = PipelineSpec(
    "toy-box",
    "detector -> the box itself as the mask (a test of the recipe)",
    (ModelRole("detector", ("tiny_detector.onnx",), "the tiny random-weight detector"),),
    f"{__name__}:build_toy_box",
)


@pytest.fixture
def toy() -> Iterator[PipelineSpec]:
    register_pipeline(TOY)  # a shipped pipeline: one more entry in PIPELINES instead
    try:
        yield TOY
    finally:
        PIPELINES.pop(TOY.name)


def test_recipe_toy_pipeline_runs_through_the_cli(toy, capsys) -> None:
    argv = ["detect", IMAGE, "--item", "water_bottle", "--models", str(FIX)]
    code = main([*argv, "--pipeline", "toy-box", "--confidence", "0", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["pipeline"] == "toy-box" and out["mask_method"] == "box"
    x1, y1, x2, y2 = box_pixels(out["box_xyxy"], (376, 672))
    assert abs(out["mask_pixels"] - (x2 - x1) * (y2 - y1)) <= 2 * (x2 - x1 + y2 - y1)
    assert out["mask_check"]["box_iou"] > 0.95 and out["rejected"] is None
    PIPELINES.pop(TOY.name)
    try:
        with pytest.raises(SystemExit):  # not registered: argparse's invalid choice
            main([*argv, "--pipeline", "toy-box"])
    finally:
        PIPELINES[TOY.name] = TOY
    assert "invalid choice" in capsys.readouterr().err


def test_recipe_toy_pipeline_in_configs_and_the_task(toy) -> None:
    data = yaml.safe_load(default_task_config_path().read_text())
    data["perception"]["pipeline"] = "toy-box"
    cfg = task_config_from_dict(data)
    assert cfg.perception.pipeline == "toy-box"
    perceiver = ModelPerceiver.from_task_config(cfg, models_dir=FIX, threads=1, precision="fp32")
    pipe = perceiver.pipeline
    assert pipe.pipeline == "toy-box" and isinstance(pipe.masks, BoxMask)
    res = pipe.segment(RGB, (200, 100, 300, 250))
    assert res.method == "box" and int(res.mask.sum()) == 100 * 150
    for cmd, more in {"bench": [], "perf": [], "evaluate": ["--data", "x"]}.items():
        args = build_parser().parse_args([cmd, "--pipeline", "toy-box", *more])
        assert args.pipeline in ("toy-box", ["toy-box"])
    data["perception"]["pipeline"] = "three-stage"
    with pytest.raises(InputError, match=r"perception.pipeline.*toy-box"):
        task_config_from_dict(data, source="t.yaml")


# ------------------------------------------------------------ the registry itself
@pytest.fixture(scope="module")
def models_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("models")
    for role, stem in (
        ("detector", "tiny_detector_dynamic"),
        ("object-detector", "tiny_detector_dynamic"),  # class-agnostic stand-in
        ("crop-segmenter", "tiny_segmenter"),
        ("one-stage", "tiny_segmenter_items"),
        ("paper-segmenter", "tiny_segmenter"),
    ):
        shutil.copy(FIX / f"{stem}.onnx", d / MODEL_FILES[role])
    return d


@pytest.mark.parametrize("name", list(PIPELINES))
def test_shipped_specs_match_what_their_builders_build(models_dir: Path, name: str) -> None:
    spec = check_pipeline(name)
    assert callable(load_builder(spec)) and spec.description
    cfg = PipelineConfig(
        pipeline=name,
        models_dir=models_dir,
        threads=1,
        detector_confidence=0.4,
        decode_confidence=0.2,
        segmenter_confidence=0.3,
        iou=0.6,
    )
    pipe = PerceptionPipeline.from_config(cfg)
    assert pipe.pipeline == name and set(pipe.models) == set(spec.role_names)
    assert pipe.promptable == spec.promptable
    assert {r: p.name for r, p in model_paths(name, models_dir).items()} == {
        r: Path(m.path).name for r, m in pipe.models.items()
    }
    # thresholds arrive through the constructors
    assert pipe.confidence == 0.4 and pipe.iou == 0.6
    first = pipe.first_pass
    assert first is not None and first.confidence == 0.2
    assert first.iou == 0.6
    if pipe.segmenter is not None:
        assert pipe.segmenter.confidence == 0.3
        assert pipe.segmenter.agnostic is True
    assert pipe.detector_zoom is None or pipe.detector_zoom.input_size == (384, 672)
    if not spec.promptable:
        with pytest.raises(InputError, match=f"the {name} pipeline has no separate"):
            pipe.segment(RGB, (200, 100, 300, 250))


def _spec(**kw: object) -> PipelineSpec:
    args: dict[str, object] = {
        "name": "x",
        "description": "d",
        "roles": (ModelRole("detector", ("a.onnx",), "d"),),
        "builder": "m:f",
    }
    return PipelineSpec(**(args | kw))  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"name": ""}, "pipeline name"),
        ({"name": "a,b"}, "pipeline name"),
        ({"builder": "nocolon"}, "module:function"),
        ({"roles": (ModelRole("detector", ("a.onnx",), ""),) * 2}, "appears twice"),
    ],
)
def test_bad_specs_raise(kw: dict[str, object], match: str) -> None:
    with pytest.raises(InputError, match=match):
        _spec(**kw)


def test_bad_roles_builders_and_names_raise(models_dir: Path) -> None:
    with pytest.raises(InputError, match="model role must be one of"):
        ModelRole("classifier", ("a.onnx",), "")
    with pytest.raises(InputError, match=".onnx names"):
        ModelRole("detector", ("a.pt",), "")
    with pytest.raises(InputError, match="cannot be imported"):
        load_builder(_spec(builder="lightgrasp.nope:f"))
    with pytest.raises(InputError, match="cannot be imported"):
        load_builder(_spec(builder="lightgrasp.pipelines:nope"))
    with pytest.raises(InputError, match="not callable"):
        load_builder(_spec(builder="lightgrasp.pipelines:DEFAULT_PIPELINE"))
    with pytest.raises(InputError, match="unknown pipeline 'three-stage': expected one of"):
        check_pipeline("three-stage")
    with pytest.raises(InputError, match="already registered"):
        register_pipeline(PIPELINES["one-stage"])
    with pytest.raises(InputError, match="unknown precision"):
        PipelineConfig(precision="int4")
    assert model_file_name("a.onnx") == "a.onnx"
    det = (ModelRole("detector", ("tiny_detector.onnx",), ""),)
    one = "lightgrasp.perception.builders:one_stage"
    wrong = _spec(name="wrong-builder", builder=one, roles=det)
    register_pipeline(wrong)  # its builder wants a one-stage model the spec does not list
    try:
        with pytest.raises(InputError, match="needs a one-stage model; its spec lists detector"):
            PerceptionPipeline.from_config(PipelineConfig(pipeline="wrong-builder", models_dir=FIX))
    finally:
        PIPELINES.pop("wrong-builder")


def test_docs_table_is_the_registry() -> None:
    text = (ROOT / "docs" / "perception.md").read_text()
    begin, end = "<!-- pipelines: begin -->\n", "\n<!-- pipelines: end -->"
    assert begin in text and end in text
    assert text.split(begin, 1)[1].split(end, 1)[0] == markdown_table()
