"""The task's :class:`~lightgrasp.task.perceivers.Perceiver` backed by the ONNX models
(``--perception model``): the item's best detection above the threshold, its mask from
the configured pipeline, the other objects' masks as obstacles.

    perceiver = ModelPerceiver.from_task_config(task_cfg)  # perception.pipeline, models/
    obs = perceiver.observe(frame, "tomato_soup_can")
"""

from __future__ import annotations

from pathlib import Path

from lightgrasp.config.robot import RobotConfig, load_robot_config
from lightgrasp.config.task import TaskConfig
from lightgrasp.hardware.protocols import Frame
from lightgrasp.perception.models.prompt import MaskRejectedError
from lightgrasp.perception.pipeline import PerceptionPipeline, PerceptionResult
from lightgrasp.perception.settings import pipeline_config
from lightgrasp.task.perceivers import ItemNotFoundError, ItemObservation


class ModelPerceiver:
    """Detector + segmenter (or one of the other pipelines) on each frame."""

    name = "model"

    def __init__(self, pipeline: PerceptionPipeline) -> None:
        self.pipeline = pipeline
        self.last: PerceptionResult | None = None

    @classmethod
    def from_task_config(
        cls,
        task_cfg: TaskConfig,
        *,
        pipeline: str | None = None,
        models_dir: str | Path | None = None,
        threads: int = 2,
        robot_cfg: RobotConfig | None = None,
        precision: str | None = None,
    ) -> ModelPerceiver:
        """Thresholds and the minimum mask size from the task configuration, the valid
        depth range from the robot's camera (``robot_cfg``, default the shipped robot
        config): :func:`~lightgrasp.perception.settings.pipeline_config`. Missing model
        files raise :class:`~lightgrasp.errors.ModelNotInstalledError`. ``pipeline``
        overrides the configuration's ``perception.pipeline``, ``precision`` its
        ``perception.precision``."""
        robot = robot_cfg if robot_cfg is not None else load_robot_config()
        cfg = pipeline_config(
            task_cfg, robot, pipeline=pipeline, models_dir=models_dir, threads=threads,
            precision=precision,
        )  # fmt: skip
        return cls(PerceptionPipeline.from_config(cfg))

    def observe(
        self,
        frame: Frame,
        item: str,
        *,
        min_confidence: float | None = None,
        expected_box: tuple[float, float, float, float] | None = None,
    ) -> ItemObservation:
        """The item's observation; :class:`ItemNotFoundError` when it is not detected above
        the threshold (``min_confidence``, else the configured one),
        :class:`MaskRejectedError` when its mask fails the box check. ``expected_box``:
        detect in a crop around it (:meth:`PerceptionPipeline.run`)."""
        res = self.pipeline.run(
            frame.rgb, item, depth=frame.depth, confidence=min_confidence,
            expected_box=expected_box,
        )  # fmt: skip
        self.last = res
        if res.target is None:
            seen = ", ".join(sorted(set(res.detections.names))) or "nothing"
            raise ItemNotFoundError(f"{item} not detected (saw: {seen})")
        if res.mask is None:
            raise MaskRejectedError(f"{item}: {res.rejected}")
        x1, y1, x2, y2 = (float(v) for v in res.detections.xyxy[res.target])
        return ItemObservation(
            name=item,
            mask=res.mask,
            obstacles=res.obstacles,
            confidence=res.confidence,
            box_xyxy=(x1, y1, x2, y2),
            timings_s=dict(res.timings_s),
            passes=res.passes,
        )
