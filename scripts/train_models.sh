#!/usr/bin/env bash
# End to end: generate the grocery dataset, train the detector and the segmenters,
# export ONNX, evaluate on the test split. Every step is resumable: re-run the script
# after an interruption (a killed session) and it continues where it stopped:
#   - the generator skips frames already written (same seed -> same bytes);
#   - training resumes from runs/train/NAME/weights/last.pt, or from
#     models/checkpoints/NAME_last.pt when the runs folder is gone;
#   - a finished run is only re-exported and re-evaluated.
# Usage (from the repository root; see docs/dataset.md):
#   nohup nice -n 19 scripts/train_models.sh > runs/logs/train_models.log 2>&1 &
#   STEPS="data det" scripts/train_models.sh      # only some steps
# Environment: DATA (dataset folder), NUM_TRAIN / NUM_VAL / NUM_TEST, SEED, EPOCHS_DET,
# EPOCHS_DET2, EPOCHS_SEG_ITEMS, EPOCHS_SEG, IMGSZ, IMGSZ_CROPS, EPOCHS_CROPS, EXPORT_CROPS, WORKERS (render processes), TRAIN_PY
# (python with ultralytics). Steps run one after the other; on 2 cores two `train` steps
# can run side by side (STEPS="det" ... & STEPS="seg-crops" ...), one torch thread each.
set -euo pipefail
cd "$(dirname "$0")/.."

DATA=${DATA:-datasets/grocery}
NUM_TRAIN=${NUM_TRAIN:-2400}
NUM_VAL=${NUM_VAL:-200}
NUM_TEST=${NUM_TEST:-400}
SEED=${SEED:-0}
IMGSZ=${IMGSZ:-320}
EPOCHS_DET=${EPOCHS_DET:-15}
EPOCHS_DET2=${EPOCHS_DET2:-10}
EPOCHS_SEG_ITEMS=${EPOCHS_SEG_ITEMS:-6}
EPOCHS_SEG=${EPOCHS_SEG:-12}
WORKERS=${WORKERS:-2}
IMGSZ_CROPS=${IMGSZ_CROPS:-256}
EXPORT_CROPS=${EXPORT_CROPS:-224x224}  # the crop segmenter runs at 224 (val: as good as 256, 0.77x the pixels)
EPOCHS_CROPS=${EPOCHS_CROPS:-6}
STEPS=${STEPS:-"data crops det det2 seg-crops seg-items seg"}
TRAIN_PY=${TRAIN_PY:-python}  # a Python with the train extra
RUN_PY=${RUN_PY:-python}

log() { echo "[$(date '+%F %T')] $*"; }
has_step() { [[ " $STEPS " == *" $1 "* ]]; }

if has_step data; then
  log "dataset: $DATA (train $NUM_TRAIN, val $NUM_VAL, test $NUM_TEST, seed $SEED)"
  MUJOCO_GL=${MUJOCO_GL:-egl} $RUN_PY -m lightgrasp.cli.main dataset --out "$DATA" \
    --split all --num "$NUM_TRAIN" --num-val "$NUM_VAL" --num-test "$NUM_TEST" \
    --seed "$SEED" --workers "$WORKERS" --quiet
fi

if has_step crops; then  # box-prompt crops of the rendered frames (seconds, no rendering)
  log "crops: $DATA/seg-crops"
  $RUN_PY -m lightgrasp.cli.main dataset crops "$DATA" --quiet
fi

# train kind run epochs imgsz [start] [more train options]
#   start: W.pt seeds a new run of the architecture (--init-weights W.pt);
#          weights:W.pt continues from W.pt in a new run (--weights W.pt).
#   OUT=file-name exports to models/OUT.onnx instead of models/RUN.onnx (--run-name RUN).
train() {
  local kind=$1 name=$2 epochs=$3 imgsz=$4 init=${5:-} resume=() out=${OUT:-$2}
  shift $(($# < 5 ? $# : 5))
  if [[ -f runs/train/$name/weights/last.pt || -f models/checkpoints/${name}_last.pt ]]; then
    resume=(--resume)
  elif [[ $init == weights:* ]]; then
    resume=(--weights "${init#weights:}")
  elif [[ -n $init ]]; then
    resume=(--init-weights "$init")
  fi
  [[ $out != "$name" ]] && resume+=(--run-name "$name")
  log "train $kind -> models/$out (run $name: ${resume[*]:-new run})"
  PYTHONPATH=src "$TRAIN_PY" -m lightgrasp.cli.main train --data "$DATA" --model "$kind" \
    --imgsz "$imgsz" --epochs "$epochs" --out "models/$out" "${resume[@]}" "$@"
}

# The segmenters start from detector weights (backbone, neck and box branch transfer):
# the crop segmenter from the detector after 8 epochs (it trained alongside the
# detector's last epochs, one core each), the one-stage model from the final detector.
has_step det && train det yolo11n_grocery_det "$EPOCHS_DET" "$IMGSZ"
# The shipped detector: a second run of EPOCHS_DET2 epochs from the first one's weights
# (a new schedule), exported to models/yolo11n_grocery_det.onnx over the first run's.
has_step det2 && OUT=yolo11n_grocery_det train det yolo11n_grocery_det2 "$EPOCHS_DET2" "$IMGSZ" \
  weights:models/checkpoints/yolo11n_grocery_det_last.pt
has_step seg-crops && train seg-crops yolo11n_grocery_seg_crops "$EPOCHS_CROPS" "$IMGSZ_CROPS" \
  models/checkpoints/yolo11n_grocery_det_init_e8.pt --export-imgsz "$EXPORT_CROPS"
has_step seg-items && train seg-items yolo11n_grocery_seg_items "$EPOCHS_SEG_ITEMS" "$IMGSZ" \
  models/checkpoints/yolo11n_grocery_det_init_e15.pt
has_step seg && train seg yolo11n_grocery_seg "$EPOCHS_SEG" "$IMGSZ" \
  models/checkpoints/yolo11n_grocery_det_init_e15.pt
log "done"
