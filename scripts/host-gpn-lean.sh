#!/usr/bin/env bash
# A GPN round on leaning targets (issue 8: Table I's failed grasps were on targets a push had
# tipped onto a neighbour, a state no earlier grasp data held; docs/training.md "Session 34"), on
# the CUDA host after a build in build-cuda:
#   1. random grasp attempts in states where a push tipped an object, that object the target
#      (collect grasps --leaning 1000, plain labels; resumes the shards of offline/grasps_lean_s34.txz);
#   2. round 1's own 8 best grasps in such states under CONFIG (on-policy: where its maximum is
#      wrong on them);
#   3. round 1 fine-tuned on both and on session 31's random and picked sets
#      (offline/grasps_s31.txz), as round 5 was;
#   4. eval gpn, round 1 and the new round side by side, on fresh scenes (seeds 1000 and 3000)
#      and on fresh leaning states (--leaning 1000, seeds 1000-1003, 20 scenes each), all at once
#      on the host's cores.
# Parts, in the order given: collect (1 and 2; the shards as OUT/grasps_lean_s34.txz), train (3:
# OUT/gpn_V.pt, also runs/gpn_V.pt), eval (4: OUT/eval_V.tgz). The parts resume from runs/ on a warm machine.
#   OUT=dir [CAP_LEAN=150] [CAP_TOP=90] [MINUTES=2.5] [LR=5e-4] [CONFIG=configs/fingers_soft.json] [V=l1] \
#     scripts/host-gpn-lean.sh collect train eval
set -uo pipefail
cd "$(dirname "$0")/.."
B=${BIN:-build-cuda/moretree}
CONFIG=${CONFIG:-configs/fingers_soft.json}
V=${V:-l1}
T0=$(date +%s)
stamp() { echo "== $1 at $(( $(date +%s) - T0 )) s"; }
source scripts/host-gpn-parts.sh
mkdir -p runs
if [ -f offline/grasps_s31.txz ] && [ ! -d runs/grasps_random_s31 ]; then
  tar xJf offline/grasps_s31.txz -C runs && stamp "unpacked s31"
fi
if [ -f offline/grasps_lean_s34.txz ] && [ ! -d runs/grasps_lean_s34 ]; then
  tar xJf offline/grasps_lean_s34.txz -C runs && stamp "unpacked lean"
fi
for part in "$@"; do
  case $part in
    collect)
      timeout "${CAP_LEAN:-150}" $B collect grasps --leaning 1000 --scenes 3000 --physics 48 --seed 201 \
        --out runs/grasps_lean_s34 2>/dev/null | tail -2
      stamp "leaning, random grasps"
      timeout "${CAP_TOP:-90}" $B collect grasps --config "$CONFIG" --leaning 1000 --scenes 1500 --physics 8 \
        --around 0 --top 8 --gpn data/models/gpn_r1.pt --device cuda --precision fp16 --seed 202 \
        --out runs/grasps_leantop_s34 2>/dev/null | tail -3
      stamp "leaning, round 1's best grasps"
      tar cf - -C runs grasps_lean_s34 grasps_leantop_s34 | xz -T0 -6 > "$OUT/grasps_lean_s34.txz"
      ls -la "$OUT/grasps_lean_s34.txz"; stamp shards ;;
    train)
      DATA=runs/grasps_lean_s34,runs/grasps_leantop_s34
      [ -d runs/grasps_random_s31 ] && DATA=runs/grasps_random_s31,$DATA
      gpn_train "$DATA" data/models/gpn_r1.pt 5 "${MINUTES:-2.5}" "${LR:-5e-4}" ;;
    eval)
      gpn_eval "data/models/gpn_r1.pt runs/gpn_$V.pt" ;;
    *) echo "host-gpn-lean.sh: unknown part '$part' (collect, train, eval)"; exit 2 ;;
  esac
done
