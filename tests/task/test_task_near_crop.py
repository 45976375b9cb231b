"""The near view is told where the far view saw the item: the far detection's points,
carried through the base motion, project onto the item in the near image."""

from lightgrasp.perception.detections import box_iou
from lightgrasp.task import Outcome


def test_near_detection_gets_the_far_estimate_projected(make_rig) -> None:
    rig = make_rig(items=("soup_can", "water_bottle"))
    res = rig.task.run_item("soup_can")
    assert res.outcome is Outcome.DELIVERED, res.reason
    far, near = rig.log.of_kind("detection")[:2]
    assert far["expected_box"] is None  # nothing known before the far view
    assert near["expected_box"] is not None and res.near is not None
    # the oracle's mask box in the near view: the projection lands on it
    iou = box_iou(near["expected_box"], res.near.observation.box_xyxy)[0, 0]
    assert iou > 0.7, (near["expected_box"], res.near.observation.box_xyxy)
