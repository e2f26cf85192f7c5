#!/usr/bin/env bash
# A GPN round on robust labels (issue 3; run in session 30, docs/training.md "Session 30"), on the CUDA host after a
# build in build-cuda: random grasp attempts and round 1's own 8 best grasps per state, both
# collected with --robust (a grasp that held counts only if it also holds moved 1 px either way
# along its closing axis), then round 1 fine-tuned on both, then eval gpn under the project's
# gate on session 13's 50 scenes (seed 1000) and on a set no session tuned on (seed 3000), round
# 1 beside it. Each collection is capped and resumable (the same command goes on).
#   OUT=dir [ROBUST=1] [CAP_RANDOM=200] [CAP_TOP=90] [MINUTES=3] scripts/host-gpn-robust.sh
set -uo pipefail
cd "$(dirname "$0")/.."
B=${BIN:-build-cuda/moretree}
K=${ROBUST:-1}
F=(--config configs/fingers.json)
T0=$(date +%s)
stamp() { echo "== $1 at $(( $(date +%s) - T0 )) s"; }
timeout "${CAP_RANDOM:-200}" $B collect grasps --scenes 2400 --physics 48 --seed 1 --robust $K \
  --out runs/grasps_random_rb$K 2>/dev/null | tail -2
stamp random
timeout "${CAP_TOP:-90}" $B collect grasps "${F[@]}" --scenes 800 --physics 8 --around 0 --top 8 \
  --gpn data/models/gpn_r1.pt --device cuda --precision fp16 --seed 114 --robust $K \
  --out runs/grasps_top4g_rb$K 2>/dev/null | tail -3
stamp on-policy
$B train gpn --data runs/grasps_random_rb$K,runs/grasps_top4g_rb$K --init data/models/gpn_r1.pt \
  --out "$OUT/gpn_r4rb$K.pt" --device cuda --epochs 2 --minutes "${MINUTES:-3}" --batch 64 --lr 5e-4 \
  --seed 4 2>&1 | grep -v "^  step" | tail -4
stamp train
for s in 1000 3000; do
  for m in data/models/gpn_r1.pt "$OUT/gpn_r4rb$K.pt"; do
    [ -f "$m" ] || continue
    echo "eval $(basename $m) seed $s:"
    timeout 120 $B eval gpn "${F[@]}" --model "$m" --device cuda --seed $s --scenes 50 \
      --cases offline/cases/hard --out "$OUT/eval_$(basename $m .pt)_$s.json" 2>&1 | tail -3
  done
done
stamp eval
