#!/usr/bin/env bash
# PPN data and training on the CUDA host (after a build in build-cuda, e.g. by
# scripts/host-gpn-bench.sh with no steps): `collect mcts` at budget 300 on generated scenes with
# the shipped GPN (resumable: each scene's shard is written whole, a rerun skips it), then
# `train ppn` with the paper's two stages, ended cleanly before MINUTES and resumed by the next
# run (the checkpoint, its .adam and .train.json in OUT). Chain runs across the host's 10-minute
# commands: carry runs/mcts and OUT back and forth (or keep the machine warm) and rerun.
# SCHEDULE="--batch 64,224 --lr 2.8e-4,2.8e-5 --epochs 5,2" (train ppn's flags) replaces the paper's
# schedule; a resumed run must get the same flags. GPN= (default data/models/gpn.pt, session 18's),
# CONFIG= (a config file for the search and the gate) and SEED= (default 7; each seed its own
# scene list) pick the collection; DATA= its folder (default runs/mcts). RETRY= is the collection's
# search.retry_grasps (default false, as every collection before session 41: session 41's seed 40 ran
# with it on and made 90 scenes in 515 s, 1,729 transitions a scene, against session 39's 259 scenes
# and 566 a scene: its episodes went on after the GPN's failed grasps). With MINUTES=0 the records
# are packed into OUT/<DATA's name>.txz (xz: the device brings back files of at most 16 MiB).
#   OUT=dir [SCENES=300] [CAP=300] [MINUTES=3 (0: collect only)] [FRACTION=1] [WIDTH=0.25] [SCHEDULE=flags]
#     [GPN=file] [CONFIG=file] [SEED=7] [DATA=runs/mcts] [RETRY=false] scripts/host-train-ppn.sh
set -uo pipefail
cd "$(dirname "$0")/.."
B=${BIN:-build-cuda/moretree}
DATA=${DATA:-runs/mcts}
# Session 18's shards travel as offline/mcts.tgz (carry offline/): unpacked once per machine.
if [ ! -d "$DATA" ] && [ "$DATA" = runs/mcts ] && [ -f offline/mcts.tgz ]; then
  mkdir -p runs && tar xzf offline/mcts.tgz -C runs && echo "unpacked offline/mcts.tgz: $(ls runs/mcts | grep -c shard) shards"
fi
T0=$(date +%s)
stamp() { echo "== $1 at $(( $(date +%s) - T0 )) s"; }
# Its log (the progress bar, warnings, and an abort's message) goes to /tmp/collect_mcts.log;
# a failure other than the cap prints the log's end.
CFG=(); [ -n "${CONFIG:-}" ] && CFG=(--config "$CONFIG")
timeout "${CAP:-300}" $B collect mcts "${CFG[@]}" --set search.retry_grasps="${RETRY:-false}" --scenes "${SCENES:-300}" --budget 300 --targets 2 --seed "${SEED:-7}" \
  --gpn "${GPN:-data/models/gpn.pt}" --device cuda --precision fp16 --out "$DATA" 2>/tmp/collect_mcts.log | tail -1
rc=${PIPESTATUS[0]}
LOG=$(tr '\r' '\n' < /tmp/collect_mcts.log)
[ "$rc" = 0 ] || [ "$rc" = 124 ] || { echo "collect mcts: rc=$rc"; tail -5 <<< "$LOG"; }
grep "scenes," <<< "$LOG" | tail -1
stamp collect
if [ "${MINUTES:-3}" = 0 ]; then  # collection only
  mkdir -p "$OUT" && tar -C "$(dirname "$DATA")" -cJf "$OUT/$(basename "$DATA").txz" "$(basename "$DATA")" &&
    ls -l "$OUT/$(basename "$DATA").txz"
  exit 0
fi
RESUME=(); [ -f "$OUT/ppn.pt.train.json" ] && RESUME=(--resume)
$B train ppn --data "$DATA" --out "$OUT/ppn.pt" "${RESUME[@]}" --width "${WIDTH:-0.25}" --fraction "${FRACTION:-1}" \
  --device cuda ${SCHEDULE:-} --stop-after "${MINUTES:-3}" --curve "$OUT/ppn_curve.csv" | grep -v "^  stage . step"
stamp train
