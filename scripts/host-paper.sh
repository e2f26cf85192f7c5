#!/usr/bin/env bash
# The paper's evaluation on the CUDA host (issue 8, "Reproduce the paper"), into one resumable
# study (OUT/study.db): a killed or capped step loses at most its episodes in flight, and the same
# command again skips the finished ones. Parts, in the order given:
#   t1     Table I: the 22 hard cases, MCTS and MORE at budgets 10, 20, 50, and the PPN policy
#   t2     Table II: the 10 simple cases at budget 50, the three methods
#   f8     Fig. 8: MORE at budgets 10, 20, 50 with the PPN of each data size (PPN10 PPN25 PPN50
#          PPN), through `moretree sweep`
#   tables the study's tables (OUT/tables.md), its figures and notebook (OUT/results/)
#   bench  the host's benchmark profile (`moretree bench all`, OUT/bench_all/)
# After a build in build-cuda (e.g. scripts/host-gpn-bench.sh with no steps). Needs offline/cases.
# GPN= picks the grasp network (default data/models/gpn.pt) and CONFIG= a config file for every
# part (the project's gate: GPN=data/models/gpn_r1.pt CONFIG=configs/fingers.json, session 24).
#   OUT=dir PPN=ppn.pt [PPN10= PPN25= PPN50=] [GPN=gpn.pt] [CONFIG=file] [TRIALS=5] [THREADS=16] [LIMIT=0]
#     [DEVICE=cuda] [PRECISION=fp16] [BIN=build-cuda/moretree] scripts/host-paper.sh t1 t2 f8 tables bench
set -uo pipefail
cd "$(dirname "$0")/.."
B=${BIN:-build-cuda/moretree}
CASES=${CASES:-offline/cases}
mkdir -p "$OUT" || exit 2
DB=$OUT/study.db
[ -n "${PPN:-}" ] && [ -f "$PPN" ] || { echo "host-paper.sh: PPN=$PPN: no such checkpoint"; exit 2; }
GPN=${GPN:-data/models/gpn.pt}
[ -f "$GPN" ] || { echo "host-paper.sh: GPN=$GPN: no such checkpoint"; exit 2; }
CFG=(); [ -n "${CONFIG:-}" ] && CFG=(--config "$CONFIG")
NET=(--gpn "$GPN" --device "${DEVICE:-cuda}" "${CFG[@]}")
[ "${DEVICE:-cuda}" = cpu ] || NET+=(--precision "${PRECISION:-fp16}")
RUN=(--trials "${TRIALS:-5}" --threads "${THREADS:-16}" --limit "${LIMIT:-0}" --db "$DB")
T0=$(date +%s)
stamp() { echo "== $1 done at $(( $(date +%s) - T0 )) s"; }
for part in "$@"; do
  case $part in
    t1) $B eval --cases "$CASES/hard" --methods mcts,more,ppn --budgets 10,20,50 "${RUN[@]}" "${NET[@]}" \
          --ppn "$PPN" --data-label 100% 2>&1 | grep -v "episodes done" | tail -12 ;;
    t2) $B eval --cases "$CASES/simple" --methods mcts,more,ppn --budgets 50 "${RUN[@]}" "${NET[@]}" \
          --ppn "$PPN" --data-label 100% 2>&1 | grep -v "episodes done" | tail -8 ;;
    f8) spec=$OUT/fig8.json
        ppns="{\"label\": \"100%\", \"file\": \"$(realpath "$PPN")\"}"
        for f in 50:${PPN50:-} 25:${PPN25:-} 10:${PPN10:-}; do
          [ -n "${f#*:}" ] && ppns="{\"label\": \"${f%%:*}%\", \"file\": \"$(realpath "${f#*:}")\"}, $ppns"
        done
        cat > "$spec" <<EOF
{"cases": ["$(realpath "$CASES/hard")"], "methods": ["more"], "budgets": [10, 20, 50], "ppn": [$ppns],
 "threads": [${THREADS:-16}], "trials": ${TRIALS:-5}, "limit": ${LIMIT:-0}, "gpn": "$(realpath "$GPN")",
 "device": "${DEVICE:-cuda}"$([ "${DEVICE:-cuda}" = cpu ] || echo ", \"precision\": \"${PRECISION:-fp16}\"")}
EOF
        $B sweep --spec "$spec" --db "$DB" "${CFG[@]}" 2>&1 | grep -v "episodes done" | tail -12 ;;
    tables) $B tables --db "$DB" | tee "$OUT/tables.md"
            { echo; echo "Failed grasps, and where the target was not retrieved:"; echo; $B tables --db "$DB" --failures; } | tee -a "$OUT/tables.md"
            $B export figures --db "$DB" --out "$OUT/results/figures" 2>&1 | tail -2
            $B export notebook --db "$DB" --out "$OUT/results/study.ipynb" 2>&1 | tail -2 ;;
    bench) $B bench all --device "${DEVICE:-cuda}" --cases "$CASES/hard" --gpn "$GPN" "${CFG[@]}" --out "$OUT/bench_all" 2>&1 | tail -20 ;;
    *) echo "host-paper.sh: unknown part '$part' (t1 t2 f8 tables bench)"; exit 2 ;;
  esac
  stamp "$part"
done
