# yaml-language-server: $schema=../docs/schemas/task.json
# The pick-and-pack task (paper section 2.4-2.5). Metres, degrees where the key says so.
# Loaded by lightgrasp.config.load_task_config; unknown keys are errors.
perception:
  camera_side: left             # primary sensor; the right one is the fallback
  # --perception model: two-stage-crop (detector -> segmenter on a crop around the box;
  # ours, default) | two-stage-full (the paper's: segment the whole frame, keep the mask
  # best matching the box) | one-stage (YOLO11n-seg over the items) | detector+fallback
  # (no segmentation model: depth discontinuity / GrabCut inside the box)
  pipeline: two-stage-crop
  # Model files: auto (per model, its INT8 file - models/*_int8.onnx, onnxruntime static
  # quantization, within the accuracy bar: docs/perception.md "INT8" - where that runs
  # faster on this machine than the FP32 one, else FP32; timed once per machine and
  # cached in ~/.cache/lightgrasp/precision.json) | int8 | fp32. A model with no INT8
  # file runs FP32 under auto; int8 asks for every model's INT8 file.
  precision: auto
  detector_confidence: 0.7      # paper: YOLO11n threshold
  # The far view (from ~1.5 m, before the base alignment) only locates the item to drive
  # to it; the near view after the alignment detects it again at detector_confidence and
  # gives the grasp. Small items at 1.5 m (a lying toothpaste box: ~40 x 12 px) score
  # 0.4-0.7 with the shipped detector, so the coarse view accepts 0.5 (ours; the paper
  # uses one threshold).
  far_detector_confidence: 0.5
  # The far view detects once where the grasp board's space (configs/world.yaml, up to
  # this height above the board top: the tallest item) lies in the image, at the zoom
  # pass's scale; the whole frame (+ the zoom pass) only when that finds nothing or cuts
  # the item. 0: always the whole frame.
  far_search_height_m: 0.40
  segmenter_confidence: 0.6     # paper: FastSAM threshold
  # The class-agnostic segmenter (two-stage-crop-objects: clear the shelf, --target) scores
  # products it never saw lower; its own quality gate (mask vs box) does the rejecting.
  # Chosen on the objects set's in-family val split (grid 0.6 / 0.4 / 0.25 / 0.15: val mean
  # mask IoU INT8 0.908 / 0.923 / 0.928 / 0.931), before any held-out frame was scored.
  object_segmenter_confidence: 0.15
  posture_method: depth         # depth (ours) | paper (centroid-enhanced point distance)
  min_mask_pixels: 60           # smaller masks count as "not detected" (egg at 1.1 m: ~135 px)
alignment:
  # After the far detection the base moves so that the item sits this far in front of
  # the arm base (x) and this far to its side (y): the paper's "designed distance".
  designed_x_m: 0.68
  designed_y_m: 0.0
  place_x_m: 0.68               # the delivery slot this far in front of the arm base
  # Near view: the camera is placed on the line of sight, this far from the item, with
  # the tool level and pointing at the shelf (paper: camera pitched 25 deg).
  near_view_distance_m: 0.36
  max_alignment_error_m: 0.05   # far vs near estimate disagreeing more than this -> re-detect
motion:
  pregrasp_distance_m: 0.10     # back-off along the approach before / after the grasp
  lift_height_m: 0.04           # lift off the board before retreating
  place_clearance_m: 0.008      # release this far above the table top
  carry_clearance_m: 0.08       # item bottom above the table top while driving
  # After the release the TCP backs off, then rises straight up to this height above the
  # table top (above the tallest item, a 254 mm spray) before the joint move back to the
  # observe pose, whose path would otherwise swing the open fingers through the items.
  return_clearance_m: 0.30
  grip_force_n: 20.0            # paper: 20 N (the least force)
  # Heavier items get more: max(grip_force_n, grip_force_per_kg_n x the item's catalogue
  # mass), within the gripper's force range. A 550 g spray held at 20 N turns in the
  # fingers while the base drives (10 deg at the table), stands tilted on release and
  # falls onto the retreating fingers; 80 N/kg: 44 N. 0 keeps the paper's single force.
  grip_force_per_kg_n: 80.0
  settle_s: 0.3
retries:
  detection_attempts: 2         # fallback 2: re-position and retry
  # A far view that misses the item re-positions 0.15 m sideways (alternating) and this
  # much closer to the shelf per retry: from 1.5 m a 6 cm item is ~13 px wide, from
  # 1.1 m ~18 px (the near view after the alignment is at ~0.7 m).
  far_retry_approach_m: 0.4
  value_retries: 1              # fallback 4: one automated retry, then critical_error
