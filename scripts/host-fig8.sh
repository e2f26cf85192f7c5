#!/usr/bin/env bash
# Fig. 8 with the shipped PPN's records (run in session 40: docs/results/s40/fig8/), on
# the CUDA host after a build in build-cuda. Parts, in the order given:
#   train  unpack data/records/mcts_s39.txz into runs/ where it is not there yet, hold out every
#          6th scene (index % 6 == 3, into runs/held39: host-budget.sh's hold_out, as for v6), then train
#          the 10%, 25% and 50% PPNs with v6's flags and --best (runs/f8/ppn_f<P>[_best].pt), each
#          resumable (a run stopped by the budget goes on with --resume the next time), and
#          `eval ppn` of each best epoch on the held-out scenes
#   f8     host-paper.sh f8 tables into OUT with the three best epochs and PPN (default the
#          shipped data/models/ppn_v6.pt) as the 100% row
# The small results (curves, eval JSON, train logs) go to OUT/f8_train.tgz.
#   OUT=dir [BUDGET=seconds] [GPN=data/models/gpn_l3.pt] [CONFIG=configs/fingers_soft.json]
#     [PPN=data/models/ppn_v6.pt] scripts/host-fig8.sh train f8
set -uo pipefail
cd "$(dirname "$0")/.."
source scripts/host-budget.sh
R=runs/f8
H=runs/held39
mkdir -p $R $H
for part in "$@"; do
  case $part in
    train)
      [ -d runs/mcts_s39 ] || tar xJf data/records/mcts_s39.txz -C runs || exit 2
      hold_out runs/mcts_s39 $H
      echo "records: $(ls runs/mcts_s39 | wc -l) files, held: $(ls $H | wc -l)"
      for pf in 10:0.1 25:0.25 50:0.5; do
        p=${pf%%:*} frac=${pf#*:}
        n=$R/ppn_f$p
        r=(); [ -f $n.pt.train.json ] && r=(--resume)
        m=$(( ($(left) - 30) / 60 ))
        [ $m -ge 1 ] || { echo "== ppn_f$p: no time left"; break; }
        echo "== ppn_f$p (--fraction $frac, stop after $m min, ${r[*]:-fresh})"
        $B train ppn --data runs/mcts_s39 --width 0.25 --device cuda --min-visits 2 --batch 64,224 \
          --lr 2.8e-4,2.8e-5 --epochs 8,2 --fraction $frac --out $n.pt --best ${n}_best.pt \
          --stop-after $m --curve ${n}_curve.csv "${r[@]}" >> ${n}_train.txt 2>&1
        tail -n 40 ${n}_train.txt | grep -vE "^\s*(step|\[)" | tail -6
        [ -f ${n}_best.pt ] && timeout 60 $B eval ppn --model ${n}_best.pt --data $H --min-visits 2 \
          --device cuda --out ${n}_best_eval.json 2>&1 | tail -3
        echo "== trained at $(( $(date +%s) - T0 )) s"
      done
      tar czf $OUT/f8_train.tgz -C $R $(cd $R && ls *.csv *.json *.txt 2>/dev/null) ;;
    f8)
      for p in 10 25 50; do
        [ -f $R/ppn_f${p}_best.pt ] || { echo "host-fig8.sh: no $R/ppn_f${p}_best.pt (run the train part)"; exit 2; }
      done
      GPN=${GPN:-data/models/gpn_l3.pt} CONFIG=${CONFIG:-configs/fingers_soft.json} \
        PPN=${PPN:-data/models/ppn_v6.pt} PPN10=$R/ppn_f10_best.pt PPN25=$R/ppn_f25_best.pt \
        PPN50=$R/ppn_f50_best.pt OUT=$OUT bash scripts/host-paper.sh f8 tables ;;
    *) echo "host-fig8.sh: unknown part '$part' (train f8)"; exit 2 ;;
  esac
done
echo "done at $(( $(date +%s) - T0 )) s"
