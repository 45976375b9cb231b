"""Milliseconds of the model-side work outside the forward passes, on synthetic outputs.

Run: ``python benchmarks/bench_perception_decode.py [N]`` (default N = 200 calls). With
untrained (random-weight) models nothing passes the thresholds, so ``lightgrasp perf``
times an almost empty decode; this script times it with realistic counts instead: a
384 x 672 YOLO11 output (5292 anchors) with K objects above the threshold (each seen by
a few neighbouring anchors, as a trained model does), their masks from 32 prototypes
(96 x 168), FastSAM's box-prompt choice and the mask check, for K = 1, 5, 15.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from lightgrasp.bench.hardware import hardware_report
from lightgrasp.perception.detections import Detections
from lightgrasp.perception.models.decode import decode_masks, decode_predictions
from lightgrasp.perception.models.letterbox import letterbox, letterbox_params, to_blob
from lightgrasp.perception.models.prompt import choose_prompted, validate_mask

H, W, NM = 384, 672, 32
IMG = (376, 672)


def synthetic(k: int, nc: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    a = 5292
    p = np.zeros((4 + nc + NM, a), np.float32)
    p[:4] = rng.uniform(5, 60, (4, a))
    p[4 : 4 + nc] = rng.uniform(0, 0.2, (nc, a))
    p[4 + nc :] = rng.normal(0, 1, (NM, a))
    for j in range(k):
        cx, cy = rng.uniform(60, W - 60), rng.uniform(80, H - 80)
        w, h = rng.uniform(40, 110), rng.uniform(60, 150)
        for a_ in rng.choice(a, 4, replace=False):  # 4 anchors per object
            p[:4, a_] = cx + rng.normal(0, 2), cy + rng.normal(0, 2), w, h
            p[4 + j % nc, a_] = rng.uniform(0.75, 0.95)
    protos = rng.normal(0, 1, (1, NM, H // 4, W // 4)).astype(np.float32)
    return p[None], protos


def timed(fn, n: int) -> tuple[float, float]:
    fn()
    ts = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    v = np.asarray(ts) * 1000.0
    return float(np.median(v)), float(np.percentile(v, 90))


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    rng = np.random.default_rng(0)
    img = rng.integers(0, 255, (*IMG, 3), dtype=np.uint8)
    lb = letterbox_params(IMG, (H, W))
    print(f"CPU: {hardware_report()['cpu_model']}; N = {n}")
    print(f"{'step':44s} {'median ms':>10s} {'p90 ms':>8s}")
    med, p90 = timed(lambda: to_blob(letterbox(img, (H, W))[0]), n)
    print(f"{'letterbox + blob 672x376 -> 384x672':44s} {med:10.3f} {p90:8.3f}")
    for k in (1, 5, 15):
        pred, protos = synthetic(k, 1, rng)

        def post(pred=pred, protos=protos) -> Detections:
            raw = decode_predictions(pred, nc=1, nm=NM, confidence=0.6, iou=0.7)
            boxes = lb.to_image(raw.xyxy, clip=True)
            masks = decode_masks(raw.coeffs, protos, boxes, lb, (H, W), IMG)
            return Detections(boxes, raw.confidence, raw.class_id, masks, ("object",))

        segs = post()
        box = segs.xyxy[0]

        def prompt(segs=segs, box=box) -> None:
            k_ = choose_prompted(segs, box)
            validate_mask(segs.masks[k_], box)
            segs.masks[np.arange(len(segs)) != k_].any(axis=0)

        for name, fn in ((f"decode + NMS + masks, K = {len(segs)}", post),
                         (f"box prompt + check + obstacles, K = {len(segs)}", prompt)):  # fmt: skip
            med, p90 = timed(fn, n)
            print(f"{name:44s} {med:10.3f} {p90:8.3f}")


if __name__ == "__main__":
    main()
