#!/usr/bin/env bash
# One round of on-policy GPN training on the CUDA host (after a build in build-cuda): random
# grasp attempts (once, resumable), the current model's own best grasps on fresh scenes run with
# physics, a warm-started training on everything so far, and the two checks of the Networks
# issue with the heightmap finger check. Rounds chain: round k's model proposes round k+1's
# grasps. Needs offline/ (the cases).
#   ROUND=1 MODEL=data/models/gpn.pt OUT=dir scripts/host-gpn-round.sh
# Environment: SCENES (random scenes, default 800), TOP_SCENES (on-policy scenes per round,
# default 800), TOP (grasps per state, default 8), MINUTES (training, default 4), EVAL_SCENES,
# SKIP_EVAL (set: stop after training; eval gpn on the CPU gives the same numbers), CAP (seconds
# per collection: a shard is written whole or not at all, so a capped one trains on what it has).
set -uo pipefail
cd "$(dirname "$0")/.."
B=${BIN:-build-cuda/moretree}
R=${ROUND:-1}
MODEL=${MODEL:-data/models/gpn.pt}
# GATE: the gate's settings for the on-policy grasps and the eval (default: the heightmap check,
# 13 rows, 35 free, the published window). docs/benchmarks.md, session 13: only a gate no
# stricter than the fingers leaves room for the 97% bar, e.g.
# GATE="--set nets.finger_check=heightmap --set nets.finger_rows=11 --set nets.finger_free_px=35 --set nets.window_halve=1 --set nets.window_zero=1"
read -r -a FC <<< "${GATE:---set nets.finger_check=heightmap --set nets.finger_rows=13 --set nets.finger_free_px=35}"
T0=$(date +%s)
stamp() { echo "== $1 at $(( $(date +%s) - T0 )) s"; }
timeout "${CAP:-150}" $B collect grasps --scenes "${SCENES:-800}" --physics 48 --seed 1 --out runs/grasps_random 2>/dev/null | tail -1
stamp random
timeout "${CAP:-150}" $B collect grasps "${FC[@]}" --scenes "${TOP_SCENES:-800}" --physics 8 --around 0 --top "${TOP:-8}" \
  --gpn "$MODEL" --device cuda --precision fp16 --seed $((100 + R)) --out runs/grasps_top$R 2>/dev/null | tail -2
stamp on-policy
DATA=runs/grasps_random; for k in $(seq 1 "$R"); do DATA="$DATA,runs/grasps_top$k"; done
$B train gpn --data "$DATA" --init "$MODEL" --out "$OUT/gpn_r$R.pt" --device cuda --epochs 8 \
  --minutes "${MINUTES:-4}" --batch 64 --lr 1e-3 --seed 1 | grep -v "^  step" | tail -4
stamp train
[ -n "${SKIP_EVAL:-}" ] && exit 0
$B eval gpn "${FC[@]}" --model "$OUT/gpn_r$R.pt" --device cuda --seed 1000 --scenes "${EVAL_SCENES:-50}" \
  --cases offline/cases/hard --out "$OUT/eval_r$R.json" | tail -3
stamp eval
