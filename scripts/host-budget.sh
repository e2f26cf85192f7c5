# Sourced by the host's PPN scripts (host-s25-ppn.sh, host-s29-ppn.sh, host-fig8.sh): the call's time budget
# (BUDGET seconds from now, default 560; `left` prints what remains), a build in build-cuda
# where there is none yet, B, the binary, and hold_out SRC DST, which moves every 6th scene shard
# of SRC (scene index % 6 == 3) into DST: the held-out scenes of `eval ppn`.
T0=$(date +%s); BUDGET=${BUDGET:-560}
left() { echo $(( BUDGET - ($(date +%s) - T0) )); }
[ -x build-cuda/moretree ] || OUT=$OUT bash scripts/host-gpn-bench.sh 2>&1 | tail -8
B=build-cuda/moretree
hold_out() {
  local f i
  mkdir -p "$2"
  for f in "$1"/scene_*.shard; do
    [ -f "$f" ] || continue
    i=$(basename "$f" .shard); i=$((10#${i#scene_}))
    [ $((i % 6)) = 3 ] && mv "$f" "$2"/
  done
  return 0
}
