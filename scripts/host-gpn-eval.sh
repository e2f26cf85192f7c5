#!/usr/bin/env bash
# eval gpn of each of MODELS on the CUDA host, all at once on its cores (after a build in
# build-cuda): fresh scenes (seeds 1000 and 3000, 50 each, and the hard cases) and fresh leaning
# states (--leaning 1000, seeds 1000-1003, 20 scenes each) and states left by a failed grasp
# (--regrasp 16, the same seeds and counts; REGRASP=0 leaves them out), under CONFIG; the JSON and
# text of each into DIR, then the summary lines. Used by host-gpn-lean.sh, host-gpn-wide.sh and
# host-gpn-regrasp.sh.
# On the development machine: BIN=build/moretree DEVICE=cpu (SEEDS="1000 3000 4000" for the three
# fresh sets of docs/training.md, LEAN=0 to leave out the leaning states; JOBS runs at once).
#   MODELS="a.pt b.pt" DIR=/tmp/eval [CONFIG=configs/fingers_soft.json] [DEVICE=cuda] scripts/host-gpn-eval.sh
set -uo pipefail
cd "$(dirname "$0")/.."
B=${BIN:-build-cuda/moretree}
CONFIG=${CONFIG:-configs/fingers_soft.json}
DEVICE=${DEVICE:-cuda}
JOBS=${JOBS:-64}
mkdir -p "$DIR"
throttle() { while [ "$(jobs -rp | wc -l)" -ge "$JOBS" ]; do wait -n; done; }
for M in $MODELS; do
  n=$(basename "$M" .pt)
  for S in ${SEEDS:-1000 3000}; do
    throttle
    $B eval gpn --config "$CONFIG" --model "$M" --device "$DEVICE" --seed $S --scenes 50 \
      --cases offline/cases/hard --out "$DIR/${n}_$S.json" > "$DIR/${n}_$S.txt" 2>&1 &
  done
  for S in 1000 1001 1002 1003; do
    if [ "${LEAN:-1}" != 0 ]; then
      throttle
      $B eval gpn --config "$CONFIG" --model "$M" --device "$DEVICE" --seed $S --scenes 20 --leaning 1000 \
        --out "$DIR/${n}_lean$S.json" > "$DIR/${n}_lean$S.txt" 2>&1 &
    fi
    if [ "${REGRASP:-1}" != 0 ]; then
      throttle
      $B eval gpn --config "$CONFIG" --model "$M" --device "$DEVICE" --seed $S --scenes 20 --regrasp 16 \
        --out "$DIR/${n}_regrasp$S.json" > "$DIR/${n}_regrasp$S.txt" 2>&1 &
    fi
  done
done
wait
for f in "$DIR"/*.txt; do echo "-- $(basename "$f")"; grep -E "^eval gpn: (of all|[0-9]+ states|in [0-9]+ of|[0-9]+ of)" "$f"; done
