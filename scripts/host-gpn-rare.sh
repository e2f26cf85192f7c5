#!/usr/bin/env bash
# A GPN round with rare positives weighted up (issue 3; docs/training.md "Session 31"), on the
# CUDA host after a build in build-cuda: random grasp attempts (plain labels) and round 1's own
# 8 best grasps per state under configs/fingers_margin.json in states reached by pushes picked
# as the best of PICK by its max R (collect grasps --pick: where a search on its value leads,
# the states in which Table I's grasps failed), both capped and resumable, then
# round 1 fine-tuned on both once per value of RARES (train gpn --rare-positives R: each success
# of a state with k successes weighs max(1, R / k); 0 is the control). The checkpoints and the
# shards (tar | xz) go to OUT; eval gpn runs on the development machine.
# CONFIG (default configs/fingers_margin.json) is the gate of the on-policy collection.
#   OUT=dir [RARES="0 16"] [PICK=8] [CAP_RANDOM=130] [CAP_TOP=70] [MINUTES=1.3] [CONFIG=file] scripts/host-gpn-rare.sh
set -uo pipefail
cd "$(dirname "$0")/.."
B=${BIN:-build-cuda/moretree}
T0=$(date +%s)
stamp() { echo "== $1 at $(( $(date +%s) - T0 )) s"; }
if [ -f offline/grasps_s31.txz ] && [ ! -d runs/grasps_random_s31 ]; then
  mkdir -p runs && tar xJf offline/grasps_s31.txz -C runs && stamp unpacked
fi
timeout "${CAP_RANDOM:-130}" $B collect grasps --scenes 2400 --physics 48 --seed 1 \
  --out runs/grasps_random_s31 2>/dev/null | tail -2
stamp random
timeout "${CAP_TOP:-70}" $B collect grasps --config "${CONFIG:-configs/fingers_margin.json}" --scenes 800 --physics 8 \
  --around 0 --top 8 --pick "${PICK:-8}" --gpn data/models/gpn_r1.pt --device "${DEVICE:-cuda}" --precision "${PRECISION:-fp16}" --seed 115 \
  --out runs/grasps_top5m_s31 2>/dev/null | tail -3
stamp on-policy
for R in ${RARES:-0 16}; do
  $B train gpn --data runs/grasps_random_s31,runs/grasps_top5m_s31 --init data/models/gpn_r1.pt \
    --out "$OUT/gpn_r5w$R.pt" --device "${DEVICE:-cuda}" --epochs 2 --minutes "${MINUTES:-1.3}" --batch 64 --lr 5e-4 \
    --seed 5 --rare-positives "$R" 2>&1 | grep -v "^  step" | tail -4
  stamp "train rare $R"
done
if [ -n "${SHARDS:-1}" ] && [ ! -f offline/grasps_s31.txz ]; then
  tar cf - -C runs grasps_random_s31 grasps_top5m_s31 | xz -T0 -6 > "$OUT/grasps_s31.txz"
  ls -la "$OUT/grasps_s31.txz"; stamp shards
fi
