#!/usr/bin/env bash
# A GPN at twice the shipped width, trained from random weights on grasp data labelled with
# today's finger pads only, beside round 1 fine-tuned on the same data (issue 3's 97% bar, whose
# gap is the network's recall; docs/training.md "Session 36"). On the CUDA host after a build in
# build-cuda (scripts/host-gpn-bench.sh with no steps). The data, made on the development machine:
#   offline/grasps_s36.txz: runs/grasps_random_s36 and runs/grasps_topl3_s36 (docs/training.md)
#   data/records/grasps_lean_s35.txz: runs/grasps_lean_s34 and runs/grasps_leantop_s34
# Parts, in the order given, one training at a time (session 36 ran both at once and both
# stalled within a minute of training):
#   wide   OUT/gpn_w5.pt: width WIDTH from random weights, MIN_WIDE minutes (also runs/)
#   ft     OUT/gpn_r1x.pt: round 1 fine-tuned, 2 epochs, at most MIN_FT minutes (also runs/)
#   eval   eval gpn of MODELS (default: the two above and the shipped l3) on fresh scenes (seeds
#          1000, 3000, 50 each, and the hard cases) and on fresh leaning states (seeds 1000-1003,
#          20 scenes each), all at once on the host's cores (scripts/host-gpn-eval.sh): OUT/eval_s36.tgz
#   OUT=dir [WIDTH=0.5] [MIN_WIDE=4] [MIN_FT=2.5] [LR_WIDE=1e-3] [CONFIG=configs/fingers_soft.json] \
#     [MODELS="runs/gpn_w5.pt ..."] scripts/host-gpn-wide.sh wide ft eval
set -uo pipefail
cd "$(dirname "$0")/.."
B=${BIN:-build-cuda/moretree}
CONFIG=${CONFIG:-configs/fingers_soft.json}
T0=$(date +%s)
stamp() { echo "== $1 at $(( $(date +%s) - T0 )) s"; }
mkdir -p runs
[ -d runs/grasps_random_s36 ] || { tar xJf offline/grasps_s36.txz -C runs && stamp "unpacked s36"; }
[ -d runs/grasps_lean_s34 ] || { tar xJf data/records/grasps_lean_s35.txz -C runs && stamp "unpacked lean"; }
DATA=runs/grasps_random_s36,runs/grasps_topl3_s36,runs/grasps_lean_s34,runs/grasps_leantop_s34
for d in ${DATA//,/ }; do [ -d "$d" ] || { echo "host-gpn-wide.sh: $d: missing"; exit 2; }; done
# A stall report: when the log of the training in the background has not grown for STALL_S
# seconds (default 75; the progress lines come every 500 steps, about 30 s apart), what the
# process and the GPU are doing goes to OUT/stall.txt (session 36's trainings stopped printing
# within a minute and never finished). The training goes on.
stallReport() {
  { echo "== stalled at $(( $(date +%s) - T0 )) s (pid $1)"
    nvidia-smi --query-gpu=memory.used,memory.total,utilization.gpu,power.draw --format=csv
    nvidia-smi --query-compute-apps=pid,used_memory --format=csv
    grep -E "^(State|VmRSS|VmSize|Threads)" "/proc/$1/status"
    echo "thread states:"; cat /proc/"$1"/task/*/stat 2>/dev/null | awk '{print $3}' | sort | uniq -c
    echo "wchan: $(cat /proc/"$1"/wchan 2>/dev/null)"
    uptime; free -g
    if command -v gdb > /dev/null; then timeout 90 gdb -batch -p "$1" -ex "thread apply all bt 14" 2>&1 | grep -E "^(Thread|#)" | head -400
    else echo "no gdb"; fi; } >> "$OUT/stall.txt" 2>&1
}
watched() {  # watched LOG command...: runs it with its output in LOG, reporting stalls
  local log=$1; shift
  stdbuf -oL "$@" > "$log" 2>&1 &
  local pid=$! last=-1 still=0
  while kill -0 "$pid" 2> /dev/null; do
    sleep 5
    local size; size=$(stat -c %s "$log")
    if [ "$size" = "$last" ]; then still=$((still + 5)); else still=0; last=$size; fi
    [ "$still" -eq "${STALL_S:-75}" ] && stallReport "$pid"
  done
  wait "$pid"; local rc=$?
  grep -v "^  step" "$log"
  return $rc
}
for part in "$@"; do
  case $part in
    wide)
      watched "$OUT/train_w5.txt" $B train gpn --data "$DATA" --width "${WIDTH:-0.5}" --out "$OUT/gpn_w5.pt" \
        --device cuda --epochs 8 --minutes "${MIN_WIDE:-4}" --batch 64 --lr "${LR_WIDE:-1e-3}" --seed 36
      cp "$OUT/gpn_w5.pt" runs/  # for later calls on the same machine (OUT is new each call)
      stamp wide ;;
    ft)
      watched "$OUT/train_r1x.txt" $B train gpn --data "$DATA" --init data/models/gpn_r1.pt --out "$OUT/gpn_r1x.pt" \
        --device cuda --epochs 2 --minutes "${MIN_FT:-2.5}" --batch 64 --lr 2e-4 --seed 36
      cp "$OUT/gpn_r1x.pt" runs/
      stamp ft ;;
    eval)
      MODELS="${MODELS:-runs/gpn_w5.pt runs/gpn_r1x.pt data/models/gpn_l3.pt}" DIR=/tmp/eval_s36 CONFIG="$CONFIG" BIN=$B bash scripts/host-gpn-eval.sh
      stamp eval
      tar czf "$OUT/eval_s36.tgz" -C /tmp eval_s36 ;;
    *) echo "host-gpn-wide.sh: unknown part '$part' (wide, ft, eval)"; exit 2 ;;
  esac
done
