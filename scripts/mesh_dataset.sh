#!/bin/bash
# Frames of the mesh items (configs/mesh-items.yaml) for the class-agnostic models'
# fine-tune (issue 16), trained together with the objects set (`lightgrasp train --data
# datasets/objects --data datasets/mesh`); frame indices continue after the objects
# set's (train 900, val 120), so the two never share a file name.
# Half the mesh training frames are in the real-camera DR style. A separate test set
# (another seed) scores the fine-tune on the mesh items.
# Resumable: re-run the same command.
# Usage: scripts/mesh_dataset.sh [WORKERS]
set -euo pipefail
W=${1:-2}
MESH=datasets/mesh
ITEMS=configs/mesh-items.yaml
CFG=configs/dataset-objects.yaml
DR=configs/dataset-objects-dr.yaml
ds() { lightgrasp dataset --workers "$W" --no-sheet --quiet --items-config "$ITEMS" --seed 21 "$@"; }
ds --config "$CFG" --out "$MESH" --split val --num 150 --shard 5/5            # val 120-149
ds --config "$CFG" --out "$MESH" --split train --num 1200 --shard 7/8         # train 900-1049
ds --config "$DR" --out "$MESH" --split train --num 1200 --shard 8/8          # train 1050-1199
lightgrasp dataset --workers "$W" --quiet --items-config "$ITEMS" --seed 22 \
  --config "$CFG" --out "$MESH-test22" --split test --num 60
lightgrasp dataset crops "$MESH" --split train --quiet
lightgrasp dataset crops "$MESH" --split val --quiet
lightgrasp dataset crops "$MESH-test22" --split test --quiet
echo "mesh dataset done"
