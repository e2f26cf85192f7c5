# Sourced by the host's PPN scripts (host-s25-ppn.sh, host-s29-ppn.sh): the call's time budget
# (BUDGET seconds from now, default 560; `left` prints what remains), a build in build-cuda
# where there is none yet, and B, the binary.
T0=$(date +%s); BUDGET=${BUDGET:-560}
left() { echo $(( BUDGET - ($(date +%s) - T0) )); }
[ -x build-cuda/moretree ] || OUT=$OUT bash scripts/host-gpn-bench.sh 2>&1 | tail -8
B=build-cuda/moretree
