#!/bin/bash
# The class-agnostic training set (issue 15): the 16 catalogue items in a third of the
# frames, procedural products of the training families in the rest, every object labelled
# (configs/dataset-objects.yaml), plus a test set of the held-out families (ring, blister).
# Resumable: re-run the same command. Usage: scripts/objects_dataset.sh [DIR] [WORKERS]
set -euo pipefail
DIR=${1:-datasets/objects}
W=${2:-2}
TRAIN_FAMILIES=box,can_jar,bottle,tube,pouch,odd
HELD_OUT=ring,blister
CFG=configs/dataset-objects.yaml
ds() { lightgrasp dataset --config "$CFG" --workers "$W" --no-sheet --quiet "$@"; }
for split_num in "val 120" "train 1500"; do
  set -- $split_num
  ds --out "$DIR" --split "$1" --num "$2" --shard 1/3
  ds --out "$DIR" --split "$1" --num "$2" --shard 2/3 --random-items 16 --families "$TRAIN_FAMILIES"
  ds --out "$DIR" --split "$1" --num "$2" --shard 3/3 --random-items 16 --families "$TRAIN_FAMILIES"
done
# test: procedural products of the training families (in-family) ...
ds --out "$DIR" --split test --num 150 --random-items 16 --families "$TRAIN_FAMILIES"
# ... and of the held-out families, in a dataset of its own (another seed: other catalogues)
ds --out "$DIR-heldout" --seed 1 --split test --num 150 --random-items 6 --families "$HELD_OUT"  # Level 3 only: 6 fit a row
lightgrasp dataset crops "$DIR" --quiet
lightgrasp dataset crops "$DIR-heldout" --split test --quiet
echo "objects dataset done"
