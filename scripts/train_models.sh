#!/usr/bin/env bash
# End to end: generate the grocery dataset, train the detector and the segmenters,
# export ONNX, evaluate on the test split. Every step is resumable: re-run the script
# after an interruption (a killed session) and it continues where it stopped:
#   - the generator skips frames already written (same seed -> same bytes);
#   - training resumes from /work/datasets/runs/NAME/weights/last.pt, or from
#     models/checkpoints/NAME_last.pt when the runs folder is gone;
#   - a finished run is only re-exported and re-evaluated.
# Usage (from the repository root; see docs/dataset.md):
#   nohup nice -n 19 scripts/train_models.sh > /work/datasets/logs/train_models.log 2>&1 &
#   STEPS="data det" scripts/train_models.sh      # only some steps
# Environment: DATA (dataset folder), NUM_TRAIN / NUM_VAL / NUM_TEST, SEED, EPOCHS_DET,
# EPOCHS_SEG, IMGSZ, WORKERS (render processes), TRAIN_PY (python with ultralytics).
set -euo pipefail
cd "$(dirname "$0")/.."

DATA=${DATA:-/work/datasets/grocery}
NUM_TRAIN=${NUM_TRAIN:-2400}
NUM_VAL=${NUM_VAL:-200}
NUM_TEST=${NUM_TEST:-400}
SEED=${SEED:-0}
IMGSZ=${IMGSZ:-320}
EPOCHS_DET=${EPOCHS_DET:-15}
EPOCHS_SEG=${EPOCHS_SEG:-12}
WORKERS=${WORKERS:-2}
STEPS=${STEPS:-"data det seg seg-items"}
TRAIN_PY=${TRAIN_PY:-/work/venv-train/bin/python}
RUN_PY=${RUN_PY:-python}

log() { echo "[$(date '+%F %T')] $*"; }
has_step() { [[ " $STEPS " == *" $1 "* ]]; }

if has_step data; then
  log "dataset: $DATA (train $NUM_TRAIN, val $NUM_VAL, test $NUM_TEST, seed $SEED)"
  MUJOCO_GL=${MUJOCO_GL:-egl} $RUN_PY -m lightgrasp.cli.main dataset --out "$DATA" \
    --split all --num "$NUM_TRAIN" --num-val "$NUM_VAL" --num-test "$NUM_TEST" \
    --seed "$SEED" --workers "$WORKERS" --quiet
fi

train() {  # kind name epochs
  local kind=$1 name=$2 epochs=$3 resume=()
  if [[ -f /work/datasets/runs/$name/weights/last.pt || -f models/checkpoints/${name}_last.pt ]]; then
    resume=(--resume)
  fi
  log "train $kind -> models/$name (${resume[*]:-new run})"
  PYTHONPATH=src "$TRAIN_PY" -m lightgrasp.cli.main train --data "$DATA" --model "$kind" \
    --imgsz "$IMGSZ" --epochs "$epochs" --out "models/$name" "${resume[@]}"
}

has_step det && train det yolo11n_grocery_det "$EPOCHS_DET"
has_step seg && train seg yolo11n_grocery_seg "$EPOCHS_SEG"
has_step seg-items && train seg-items yolo11n_grocery_seg_items "$EPOCHS_SEG"
log "done"
