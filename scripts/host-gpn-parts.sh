# Sourced by the host's GPN round scripts (host-gpn-lean.sh, host-gpn-regrasp.sh): their `train`
# and `eval` parts. Needs B (the binary), OUT, V (the round's name), CONFIG and stamp.
#   gpn_train DATA INIT SEED MINUTES LR   fine-tunes INIT on DATA into OUT/gpn_V.pt (and runs/gpn_V.pt)
#   gpn_eval "MODELS"                     eval gpn of each (host-gpn-eval.sh) into OUT/eval_V.tgz
gpn_train() {
  $B train gpn --data "$1" --init "$2" --out "$OUT/gpn_$V.pt" --device cuda --epochs 2 \
    --minutes "$4" --batch 64 --lr "$5" --seed "$3" 2>&1 | grep -v "^  step" | tail -4
  cp "$OUT/gpn_$V.pt" "runs/gpn_$V.pt"  # for later calls on the same machine (OUT is new each call)
  stamp train
}
gpn_eval() {
  MODELS="$1" DIR=/tmp/eval_$V CONFIG="$CONFIG" BIN=$B bash scripts/host-gpn-eval.sh
  stamp eval
  tar czf "$OUT/eval_$V.tgz" -C /tmp "eval_$V"
}
