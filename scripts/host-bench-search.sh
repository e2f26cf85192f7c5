#!/usr/bin/env bash
# The search benchmarks of docs/benchmarks.md on a many-core host (after
# scripts/cuda-host-build.sh): the 22 published hard cases at budget 50 (and 10), plain MCTS
# and MORE, 1 to 16 tree threads, both virtual losses, and the batching server.
#   OUT=results CASES=path/to/hard [GPN=data/models/gpn.pt] scripts/host-bench-search.sh
set -euo pipefail
cd "$(dirname "$0")/.."
B=${BIN:-build-cuda/moretree}
CASES=${CASES:-../shared/cases/hard}
OUT=${OUT:-runs/host-bench}
TRIALS=${TRIALS:-3}
mkdir -p "$OUT"
run() { local name=$1; shift; echo "== $name: $*"; "$B" bench search --cases "$CASES" --out "$OUT/$name.json" "$@" | tee "$OUT/$name.txt"; }
run threads_b50 --method mcts,more --budget 50 --threads 1,2,4,8,16 --trials "$TRIALS"
run weighted_b50 --method mcts,more --budget 50 --threads 16 --trials "$TRIALS" --set search.virtual_loss=weighted
run server_b50 --method mcts,more --budget 50 --threads 16 --trials 1 --server on --server-threads 4 --pending 2
run threads_b10 --method mcts,more --budget 10 --threads 1,16 --trials "$TRIALS"
# With the trained GPN on the GPU (fp16) and the constant prior: 1 thread answered directly
# (batch 1) against 16 threads through the batching server, the same cases and budget.
if [ -n "${GPN:-}" ]; then
  G=(--gpn "$GPN" --device cuda --precision fp16 --method mcts,more --budget 50 --trials 1)
  run gpn_t1_b50 "${G[@]}" --threads 1 --server off
  run gpn_t16_b50 "${G[@]}" --threads 16 --server on --pending 2
fi
