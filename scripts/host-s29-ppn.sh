#!/usr/bin/env bash
# Session 29's PPN call (docs/cuda-host.md, item 1): build, PPN v3 on sessions 24's and 28's
# records (session 25's line plus --best), with every 6th of session 28's scenes (index % 6 == 3)
# moved out of the training data for `eval ppn`; then eval ppn of PPN v2, v3 and v3's best epoch
# on those scenes. Resumable: the same command goes on where --stop-after ended it.
# Later rounds (docs/cuda-host.md, item 2) set V, the run's name (default v3), S29=1 to add
# session 29's records (data/records/mcts_s29.txz) to the training data, and EXTRA, more flags
# for train ppn (e.g. "--max-depth 0" for the tree roots only, "--weight-decay 1e-4"); the
# defaults are session 29's run.
#   SHA=<commit> OUT=dir [BUDGET=seconds] [V=v4] [S29=1] [EXTRA="flags"] scripts/host-s29-ppn.sh
set -uo pipefail
cd "$(dirname "$0")/.."
source scripts/host-budget.sh
V=${V:-v3}
mkdir -p runs/$V runs/held28
[ -d runs/mcts_s24 ] || tar xzf data/records/mcts_s24.tgz -C runs
[ -d runs/mcts_s28 ] || tar xzf data/records/mcts_s28.tgz -C runs
DATA=runs/mcts_s24,runs/mcts_s28
if [ -n "${S29:-}" ]; then
  [ -d runs/mcts_s29 ] || tar xJf data/records/mcts_s29.txz -C runs
  DATA=$DATA,runs/mcts_s29
fi
for f in runs/mcts_s28/scene_*.shard; do
  [ -f "$f" ] || continue
  i=$(basename $f .shard); i=$((10#${i#scene_}))
  [ $((i % 6)) = 3 ] && mv $f runs/held28/
done
echo "records: $(ls runs/mcts_s24 | wc -l) + $(ls runs/mcts_s28 | wc -l) files, held: $(ls runs/held28 | wc -l)"
P=(--data $DATA --width 0.25 --device cuda --min-visits 2 --batch 64,224 --lr 2.8e-4,2.8e-5 --epochs 8,2 ${EXTRA:-})
r=(); [ -f runs/$V/ppn_$V.pt.train.json ] && r=(--resume)
m=$(( ($(left) - 60) / 60 ))
echo "== ppn_$V (stop after $m min, ${r[*]:-fresh}; ${EXTRA:-no extra flags})"
$B train ppn "${P[@]}" --out runs/$V/ppn_$V.pt --best runs/$V/ppn_${V}_best.pt --stop-after $m \
  --curve runs/$V/ppn_${V}_curve.csv "${r[@]}" 2>&1 | grep -vE "^\s*(step|\[)" | tail -16
echo "== trained at $(( $(date +%s) - T0 )) s"
for m in data/models/ppn_v2.pt runs/$V/ppn_$V.pt runs/$V/ppn_${V}_best.pt; do
  [ -f $m ] && timeout 60 $B eval ppn --model $m --data runs/held28 --min-visits 2 --device cuda \
    --out runs/$V/eval_$(basename $m .pt).json 2>&1 | tail -3
done
cp runs/$V/ppn_$V.pt runs/$V/ppn_${V}_best.pt $OUT/ 2>/dev/null
tar czf $OUT/small.tgz -C runs/$V $(cd runs/$V && ls *.csv *.json 2>/dev/null)
echo "done at $(( $(date +%s) - T0 )) s"
