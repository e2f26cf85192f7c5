#!/usr/bin/env bash
# A GPN round on the states a failed grasp leaves behind (issue 8: since session 41 an episode
# goes on after a failed grasp, and test10's first empty close knocks the leaning target onto its
# side, where l3 rates grasps across it 0.91-0.98 that fail; docs/training.md "Session 42"), on the
# CUDA host after a build in build-cuda:
#   1. random grasp attempts in states each left by a failed grasp (collect grasps --regrasp 16,
#      random failing grasps on the target);
#   2. l3's own 8 best grasps in states left by l3's own failed best grasps (--regrasp 8 --gpn l3);
#   3. l3 fine-tuned on both and on session 35's leaning sets (data/records/grasps_lean_s35.txz),
#      l3's own recipe (2 epochs, lr 2e-4);
#   4. eval gpn of l3 and the new round on fresh scenes (seeds 1000 and 3000), fresh leaning
#      states and states left by a failed grasp (scripts/host-gpn-eval.sh).
# Parts, in the order given: collect (1 and 2; the shards as OUT/grasps_regrasp_s42.txz), train
# (3: OUT/gpn_V.pt, also runs/gpn_V.pt), eval (4: OUT/eval_V.tgz). The parts resume from runs/ on a
# warm machine, and `collect` goes on from session 42's shards (data/records/grasps_regrasp_s42.txz).
#   OUT=dir [CAP_RAND=75] [CAP_TOP=90] [MINUTES=3] [LR=2e-4] [CONFIG=configs/fingers_soft.json] [V=l4] \
#     scripts/host-gpn-regrasp.sh collect train eval
set -uo pipefail
cd "$(dirname "$0")/.."
B=${BIN:-build-cuda/moretree}
CONFIG=${CONFIG:-configs/fingers_soft.json}
V=${V:-l4}
T0=$(date +%s)
stamp() { echo "== $1 at $(( $(date +%s) - T0 )) s"; }
source scripts/host-gpn-parts.sh
mkdir -p runs
[ -d runs/grasps_lean_s34 ] || { tar xJf data/records/grasps_lean_s35.txz -C runs && stamp "unpacked lean"; }
if [ -f data/records/grasps_regrasp_s42.txz ] && [ ! -d runs/grasps_regrasp_s42 ]; then
  tar xJf data/records/grasps_regrasp_s42.txz -C runs && stamp "unpacked regrasp"
fi
for part in "$@"; do
  case $part in
    collect)
      timeout "${CAP_RAND:-75}" $B collect grasps --config "$CONFIG" --regrasp 16 --scenes 3000 --physics 48 \
        --seed 421 --out runs/grasps_regrasp_s42 2>/dev/null | tail -2
      stamp "regrasp, random grasps"
      timeout "${CAP_TOP:-90}" $B collect grasps --config "$CONFIG" --regrasp 8 --scenes 1500 --physics 8 \
        --around 0 --top 8 --gpn data/models/gpn_l3.pt --device cuda --precision fp16 --seed 422 \
        --out runs/grasps_regrasptop_s42 2>/dev/null | tail -3
      stamp "regrasp, l3's best grasps"
      tar cf - -C runs grasps_regrasp_s42 grasps_regrasptop_s42 | xz -T0 -6 > "$OUT/grasps_regrasp_s42.txz"
      ls -la "$OUT/grasps_regrasp_s42.txz"; stamp shards ;;
    train)
      DATA=runs/grasps_lean_s34,runs/grasps_leantop_s34,runs/grasps_regrasp_s42,runs/grasps_regrasptop_s42
      gpn_train "$DATA" data/models/gpn_l3.pt 42 "${MINUTES:-3}" "${LR:-2e-4}" ;;
    eval)
      gpn_eval "data/models/gpn_l3.pt runs/gpn_$V.pt" ;;
    *) echo "host-gpn-regrasp.sh: unknown part '$part' (collect, train, eval)"; exit 2 ;;
  esac
done
