"""ONNX model adapters (onnxruntime, imported lazily when a model is opened).

    from lightgrasp.perception.models import YoloDetector, YoloSegmenter
    dets = YoloDetector("models/yolo11n_grocery_det.onnx")(rgb)

Modules: ``letterbox`` (input mapping), ``session`` (onnxruntime session, metadata,
class names), ``decode`` (raw YOLO outputs -> boxes, NMS, masks), ``protocols`` (what a
pipeline needs of a model), ``yolo`` (the adapters), ``prompt`` (FastSAM's box prompt
and the mask check), ``files`` (the file of each role of a pipeline).
"""

from lightgrasp.perception.models.decode import decode_masks, decode_predictions, nms
from lightgrasp.perception.models.letterbox import Letterbox, letterbox, letterbox_params
from lightgrasp.perception.models.prompt import (
    MaskCheck,
    MaskLimits,
    MaskRejectedError,
    choose_prompted,
    crop_region,
    validate_mask,
)
from lightgrasp.perception.models.protocols import Detector, Segmenter
from lightgrasp.perception.models.session import ModelFormatError, ModelInfo, open_session
from lightgrasp.perception.models.yolo import YoloDetector, YoloSegmenter

__all__ = [
    "Detector",
    "Letterbox",
    "MaskCheck",
    "MaskLimits",
    "MaskRejectedError",
    "ModelFormatError",
    "ModelInfo",
    "Segmenter",
    "YoloDetector",
    "YoloSegmenter",
    "choose_prompted",
    "crop_region",
    "decode_masks",
    "decode_predictions",
    "letterbox",
    "letterbox_params",
    "nms",
    "open_session",
    "validate_mask",
]
