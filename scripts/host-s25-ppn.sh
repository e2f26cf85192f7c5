#!/usr/bin/env bash
# Session 25's first device call (PPN v2 and Fig. 8's fractions; docs/cuda-host.md, item 4): build,
# PPN v2 on session 24's records (--min-visits 2, session 21's schedule), its held-out figures
# beside the shipped PPN's (eval ppn on the 16 held-out scenes), then the 10%, 25% and 50%
# fractions as time allows, each resumable (the same line with --resume goes on).
#   SHA=<commit> OUT=dir [BUDGET=seconds] scripts/host-s25-ppn.sh
set -uo pipefail
cd "$(dirname "$0")/.."
source scripts/host-budget.sh
mkdir -p runs/v2 runs/held
[ -d runs/mcts_s24 ] || tar xzf data/records/mcts_s24.tgz -C runs
cp runs/mcts_s24/scene_00[01][0-9]0.shard runs/held/
echo "records: $(ls runs/mcts_s24 | wc -l) files, held: $(ls runs/held | wc -l)"
P=(--data runs/mcts_s24 --width 0.25 --device cuda --min-visits 2 --batch 64,224 --lr 2.8e-4,2.8e-5 --epochs 8,2)
train() {  # NAME [flags]
  local n=$1; shift
  local r=(); [ -f runs/v2/$n.pt.train.json ] && r=(--resume)
  local m=$(( ($(left) - 40) / 60 )); [ $m -ge 1 ] || { echo "$n: no time left"; return; }
  echo "== $n (stop after $m min, ${r[*]:-fresh})"
  $B train ppn "${P[@]}" "$@" --out runs/v2/$n.pt --stop-after $m --curve runs/v2/${n}_curve.csv "${r[@]}" 2>&1 \
    | grep -vE "^\s*(step|\[)" | tail -14
  [ -f runs/v2/$n.pt ] && cp runs/v2/$n.pt $OUT/
  echo "== $n at $(( $(date +%s) - T0 )) s"
}
train ppn_v2
for m in data/models/ppn.pt runs/v2/ppn_v2.pt; do
  [ -f $m ] && timeout 90 $B eval ppn --model $m --data runs/held --min-visits 2 --device cuda \
    --out runs/v2/eval_$(basename $m .pt).json 2>&1 | tail -3
done
for f in 10 25 50; do train ppn$f --fraction 0.$f; done
tar czf $OUT/small.tgz -C runs/v2 $(cd runs/v2 && ls *.csv *.json 2>/dev/null)
echo "done at $(( $(date +%s) - T0 )) s"
