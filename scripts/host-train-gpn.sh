#!/usr/bin/env bash
# The GPN of data/models/gpn.pt, trained on the CUDA host (after scripts/cuda-host-build.sh):
# simulated grasp attempts in generated scenes, training, and the two checks of the Networks
# issue (best grasp held on fresh scenes; no false "graspable" on the hard cases).
#   OUT=results CASES=path/to/cases scripts/host-train-gpn.sh
# Environment: BIN, OUT, CASES (a folder with hard/), SCENES, MINUTES (training time cap),
# WIDTH, EVAL_SCENES, PHYSICS (grasps run with physics per state), DATA (grasp shards, resumable).
set -euo pipefail
cd "$(dirname "$0")/.."
B=${BIN:-build-cuda/moretree}
OUT=${OUT:-runs/host-gpn}
CASES=${CASES:-../shared/cases}
DATA=${DATA:-runs/grasps}
mkdir -p "$OUT"
"$B" collect grasps --scenes "${SCENES:-1000}" --physics "${PHYSICS:-48}" --seed 1 --out "$DATA" 2>/dev/null | tee "$OUT/collect.txt"
"$B" train gpn --data "$DATA" --out "$OUT/gpn.pt" --device cuda --width "${WIDTH:-0.25}" \
  --epochs "${EPOCHS:-8}" --minutes "${MINUTES:-4}" --batch 64 --lr 2e-3 --seed 1 | tee "$OUT/train.txt"
"$B" eval gpn --model "$OUT/gpn.pt" --device cuda --seed 1000 --scenes "${EVAL_SCENES:-60}" \
  --cases "$CASES/hard" --out "$OUT/eval_gpn.json" | tee "$OUT/eval.txt"
# The cross-version fixture (tests/nets/cross_version_test.cpp): a small untrained PPN made
# here, and both networks' CPU fp32 outputs on hard/test04 (copy gpn.pt to data/models/gpn.pt,
# host_ppn.pt and host_prediction.json to tests/nets/data/).
"$B" nets init --kind ppn --width 0.125 --seed 3 --out "$OUT/host_ppn.pt"
"$B" nets predict --case "$CASES/hard/test04.txt" --model "$OUT/gpn.pt" --ppn "$OUT/host_ppn.pt" \
  --gating=false --unclipped --device cpu --out "$OUT/predict_cpu"
cp "$OUT/predict_cpu/prediction.json" "$OUT/host_prediction.json"
"$B" nets predict --case "$CASES/hard/test04.txt" --model "$OUT/gpn.pt" --device cuda --out "$OUT/predict_cuda"
