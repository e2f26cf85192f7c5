#!/usr/bin/env bash
# Session 29's PPN call (docs/cuda-host.md, item 1): build, PPN v3 on sessions 24's and 28's
# records (session 25's line plus --best), with every 6th of session 28's scenes (index % 6 == 3)
# moved out of the training data for `eval ppn`; then eval ppn of PPN v2, v3 and v3's best epoch
# on those scenes. Resumable: the same command goes on where --stop-after ended it.
# Later rounds (docs/cuda-host.md, item 2) set V, the run's name (default v3), S29=1 to add
# session 29's records (data/records/mcts_s29.txz) to the training data, and EXTRA, more flags
# for train ppn (e.g. "--max-depth 0" for the tree roots only, "--weight-decay 1e-4"); the
# defaults are session 29's run. RECS= names other record folders under runs/ (each unpacked from
# data/records/NAME.tgz or .txz where it is not there yet; default "mcts_s24 mcts_s28") and HELD=
# the one whose every 6th scene is held out (default mcts_s28), e.g. RECS=mcts_s39 HELD=mcts_s39
# for records collected on the same machine by host-train-ppn.sh. BASE= names the checkpoint judged
# beside the new ones (default data/models/ppn_v2.pt; BASE= with nothing judges only the new ones).
#   SHA=<commit> OUT=dir [BUDGET=seconds] [V=v4] [S29=1] [EXTRA="flags"] [RECS="a b"] [HELD=a] [BASE=ckpt] scripts/host-s29-ppn.sh
set -uo pipefail
cd "$(dirname "$0")/.."
source scripts/host-budget.sh
V=${V:-v3}
RECS=${RECS:-mcts_s24 mcts_s28}
[ -n "${S29:-}" ] && RECS="$RECS mcts_s29"
HELD=${HELD:-mcts_s28}
H=runs/held${HELD#mcts_s}
mkdir -p runs/$V $H
DATA=
for r in $RECS; do
  if [ ! -d runs/$r ]; then
    if [ -f data/records/$r.tgz ]; then tar xzf data/records/$r.tgz -C runs
    elif [ -f data/records/$r.txz ]; then tar xJf data/records/$r.txz -C runs
    else echo "host-s29-ppn.sh: no runs/$r and no data/records/$r.tgz or .txz"; exit 2; fi
  fi
  DATA=${DATA:+$DATA,}runs/$r
done
hold_out runs/$HELD $H
echo "records: $(for r in $RECS; do ls runs/$r | wc -l; done | paste -sd+) files, held: $(ls $H | wc -l)"
P=(--data $DATA --width 0.25 --device cuda --min-visits 2 --batch 64,224 --lr 2.8e-4,2.8e-5 --epochs 8,2 ${EXTRA:-})
r=(); [ -f runs/$V/ppn_$V.pt.train.json ] && r=(--resume)
m=$(( ($(left) - 60) / 60 ))
echo "== ppn_$V (stop after $m min, ${r[*]:-fresh}; ${EXTRA:-no extra flags})"
$B train ppn "${P[@]}" --out runs/$V/ppn_$V.pt --best runs/$V/ppn_${V}_best.pt --stop-after $m \
  --curve runs/$V/ppn_${V}_curve.csv "${r[@]}" 2>&1 | grep -vE "^\s*(step|\[)" | tail -16
echo "== trained at $(( $(date +%s) - T0 )) s"
for m in ${BASE-data/models/ppn_v2.pt} runs/$V/ppn_$V.pt runs/$V/ppn_${V}_best.pt; do
  [ -f $m ] && timeout 60 $B eval ppn --model $m --data $H --min-visits 2 --device cuda \
    --out runs/$V/eval_$(basename $m .pt).json 2>&1 | tail -3
done
cp runs/$V/ppn_$V.pt runs/$V/ppn_${V}_best.pt $OUT/ 2>/dev/null
tar czf $OUT/small.tgz -C runs/$V $(cd runs/$V && ls *.csv *.json 2>/dev/null)
echo "done at $(( $(date +%s) - T0 )) s"
