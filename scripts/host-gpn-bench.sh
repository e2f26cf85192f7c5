#!/usr/bin/env bash
# One device session on the CUDA host: build, then the named steps. t1 / t16: the GPN search
# benchmark (22 hard cases at budget 50, fp16, constant prior) with 1 thread answered directly
# and with 16 threads through the batching server; t4 / t8 / t12: 4, 8, 12 threads through the
# server (the scaling curve); t16p2 / t16p4: 16 threads, 2 / 4 pending; t16p1: 16
# threads, 1 pending, channels_last; t16st: t16 with the budget counting started iterations
# (session 8's search: the threads idle at the end of each decision); t16fin: both planners counting finished
# iterations (plain MCTS's tail dropped, not waited for); t16ra0: t16 (MCTS) without rollouts simulated ahead;
# t16la0: t16 without the leaves' rollouts simulated ahead (search.leaf_ahead=0, session 21's search and
# the default since session 24); t16la1: with them (session 22's default; since session 29 the leaf is read
# as it comes back); t16ga0: t16 without MORE's greedy rollouts simulated ahead (search.greedy_ahead=false,
# session 28's search);
# t16bs: t16 with the server thread asleep while it waits for the device (nets.blocking_sync);
# t16n5 / t16n10: t16 with the tree threads 5 / 10 nicer than the server's (search.tree_nice);
# t16m0: t16 with the server not waiting for a fuller batch (server.max_wait_ms=0, the default since
# session 26); t16old: session 25's defaults (max_wait 1 ms, tree_nice 0, no prepared grasp queries);
# t16n0: t16 with tree_nice 0; t16pg0: t16 with nets.prepare_grasps off; t16sa0: t16 without
# MCTS leaves' candidates sampled while their grasp value is on its way (search.sample_ahead,
# the default since session 27); t16s2o / t16s2d: two server threads, each with a replica on a
# stream of its own (nets.own_stream) / both on the default stream; t16bso: t16s2o with the
# server threads asleep while they wait (nets.blocking_sync); t16s1 / t16s3 / t16s4: one, three,
# four server threads (since session 27 two on CUDA, each replica on its own stream); t16pool0: t16
# with the tree threads started and joined at every decision (search.thread_pool=false, session 27's
# search); t16pf0: t16 without idle threads pondering the next decision (search.ponder=false); t16poll / t16poll50: t16 with the server threads looking at the device every 20 / 50 us,
# asleep in between (nets.poll_us); prof25k: bench
# nets' phases of a grasp call at width 0.25, fp16, batches 1-16; f32w1: the fp32 capture at width 1.0;
# ncu25: Nsight Compute's time per kernel over bench nets at batch NCU_BATCH (default 8), eager passes;
# gtest: the CUDA graph test (and the cross-version and window tests) on the device; nets25 / nets1:
# bench nets at width 0.25 (data/models/gpn.pt's) and 1.0; prof25: the phases of a grasp call at
# width 0.25 without and with channels_last; t16cl / t1cl: the search with channels_last;
# t16s2: channels_last and two server threads, each with its own replica; t16prof / t1prof:
# t16 / t1 with each grasp call's phases timed (synchronised); t16g / t1g / prof25g: with the
# forward passes as CUDA graphs (nets.cuda_graphs); t16w0 / t1w0: t16 / t1 with the whole frame
# and eager passes (nets.window=0, nets.cuda_graphs=false); t16ppn: MORE-50 with a PPN
# checkpoint (tests/nets/data/host_ppn.pt), whose passes are captured too; t16mw25 / t16mw0: t16
# with the server waiting at most 0.25 ms / not at all for a fuller batch. The image kernels
# (issue 5; since session 18 the default on CUDA, nets.image_kernels=1): kgtest: their tests on
# the device (every CUDA kernel against its CPU reference, the evaluator's kernel path, the
# default on CUDA, and the CUDA graphs of both paths); ksan: compute-sanitizer memcheck and
# racecheck over the CUDA test; kbench: bench kernels at batches 1, 16, 64, 256; t16k / t1k: t16
# / t1 with nets.image_kernels=2 (on CUDA the same as the default); t16c / t1c: t16 / t1 on the
# composed torch ops (nets.image_kernels=0: the end-to-end effect of the kernels); t16kr / t1kr:
# also with nets.render_states=true (the leaves drawn by the server with the rasterize kernel);
# t16je / t1je: t16 / t1 with jemalloc preloaded (is the per-push physics slowdown at 16
# threads the allocator's?); t16gt / t1gt: t16 / t1 with glibc's allocator tuned not to give
# memory back (GLIBC_TUNABLES, no mmap'd chunks or trims); ppnprobe: train ppn's steps a second
# with torch::optim::Adam's loop and with the fused Adam step, at batches 8 to 64.
# Needs offline/ (carry it). SET="--set k=v ..." (or "--seed N") goes to every search step; TRIALS=n
# episodes per case (seeds seed .. seed + n - 1).
#   SHA=<commit> [LIMIT=cases] [TMO=seconds per step] OUT=dir scripts/host-gpn-bench.sh t1 t16 nets25 nets1
set -uo pipefail
cd "$(dirname "$0")/.."
SHA=${SHA:-unknown}
T0=$(date +%s)
SKIP_TESTS=1 CMAKE_ARGS="-DMORE_SHARED_CASES=$PWD/offline/cases -DMORE_GIT_COMMIT=$SHA" bash scripts/cuda-host-build.sh > $OUT/build.log 2>&1 || { tail -30 $OUT/build.log; exit 1; }
echo "built in $(( $(date +%s) - T0 )) s"; nvidia-smi --query-gpu=name --format=csv,noheader
lscpu | grep -E "^(Model name|CPU\(s\)|Thread\(s\) per core|Core\(s\) per socket|Socket\(s\))"
B=build-cuda/moretree
CL=(--set nets.channels_last=1)
JE=${PREFIX:-/tmp/more-prefix}/usr/lib/x86_64-linux-gnu/libjemalloc.so.2  # from offline/debs (t16je, t1je)
# glibc's allocator kept from giving memory back (no mmap'd chunks, no trimming): each munmap or
# trim of a multi-threaded process flushes the other cores' TLBs (t16gt, t1gt).
GT=glibc.malloc.mmap_threshold=33554432:glibc.malloc.trim_threshold=4294967295:glibc.malloc.top_pad=67108864
W0=(--set nets.window=0 --set nets.cuda_graphs=false)  # session 6's defaults: the whole frame, eager passes
G=(${SET:-} --gpn data/models/gpn.pt --device cuda --precision fp16 --budget 50 --trials ${TRIALS:-1} --cases offline/cases/hard --limit ${LIMIT:-0})
# One bench search step: NAME THREADS [flags]. 16 threads go through the batching server (the
# text file keeps the per-trial lines), 1 thread is answered directly. An environment given
# before the call (LD_PRELOAD, GLIBC_TUNABLES, TMO) applies to the step; SRCH_METHOD picks the
# planners (default both).
srch() {
  local name=$1 n=$2; shift 2
  if [ "$n" = 1 ]; then
    timeout ${TMO:-200} $B bench search "${G[@]}" "$@" --method ${SRCH_METHOD:-mcts,more} --threads 1 --server off --out $OUT/gpn_$name.json -v 2>&1 | grep -v " trial " | tee $OUT/gpn_$name.txt
  else
    timeout ${TMO:-200} $B bench search "${G[@]}" "$@" --method ${SRCH_METHOD:-mcts,more} --threads $n --server on --out $OUT/gpn_$name.json -v 2>&1 | tee $OUT/gpn_$name.txt | grep -v " trial "
  fi
}
for spec in "${@}"; do
  case $spec in
    t1) srch t1 1 ;;
    t16) srch t16 16 ;;
    t4|t8|t12) srch $spec ${spec#t} ;;  # the scaling curve between 1 and 16 threads
    t16st) srch t16st 16 --set search.budget_counts=started ;;
    t16fin) srch t16fin 16 --set search.budget_counts=finished ;;
    t16la0) srch t16la0 16 --set search.leaf_ahead=0 ;;
    t16la1) srch t16la1 16 --set search.leaf_ahead=1 ;;
    t16ga0) srch t16ga0 16 --set search.greedy_ahead=false ;;
    t16bs) srch t16bs 16 --set nets.blocking_sync=true ;;
    t16n5|t16n10) srch $spec 16 --set search.tree_nice=${spec#t16n} ;;
    t16m0) srch t16m0 16 --set server.max_wait_ms=0 ;;
    t16old) srch t16old 16 --set server.max_wait_ms=1 --set search.tree_nice=0 --set nets.prepare_grasps=false ;;
    t16n0) srch t16n0 16 --set search.tree_nice=0 ;;
    t16pg0) srch t16pg0 16 --set nets.prepare_grasps=false ;;
    t16sa0) srch t16sa0 16 --set search.sample_ahead=false ;;
    t16s2o) srch t16s2o 16 --server-threads 2 --set nets.own_stream=true ;;
    t16s2d) srch t16s2d 16 --server-threads 2 ;;
    t16s1|t16s3|t16s4) srch $spec 16 --server-threads ${spec#t16s} ;;
    t16pf0) srch t16pf0 16 --set search.ponder=false ;;
    t16pool0) srch t16pool0 16 --set search.thread_pool=false ;;
    t16poll|t16poll50) srch $spec 16 --set nets.poll_us=$([ $spec = t16poll ] && echo 20 || echo 50) ;;
    t16bso) srch t16bso 16 --set nets.blocking_sync=true --server-threads 2 --set nets.own_stream=true ;;
    prof25k) timeout 100 $B bench nets --device cuda --width 0.25 --batch 1,4,8,16 --precision fp16 --iterations 20 --profile --out $OUT/prof25k.json 2>&1 | tail -12 ;;
    f32w1) timeout 100 $B bench nets --device cuda --precision fp32 --width 1.0 --batch 1,4 --iterations 2 --out $OUT/f32w1.json 2>&1 | tail -6 ;;
    ncu25) NCU=$(command -v ncu || ls /opt/nvidia/nsight-compute/*/ncu /usr/local/cuda/bin/ncu 2>/dev/null | head -1)
      echo "ncu: $NCU"; [ -n "$NCU" ] && timeout ${NCU_TMO:-150} $NCU --clock-control none --metrics gpu__time_duration.sum \
        --print-summary per-kernel --csv $B bench nets --device cuda --width 0.25 --batch ${NCU_BATCH:-8} --precision fp16 \
        --iterations 20 --set nets.cuda_graphs=false --out /tmp/ncu_nets.json > $OUT/ncu25.csv 2> $OUT/ncu25.err; echo "ncu rc=$?"; tail -3 $OUT/ncu25.err ;;
    gtest) timeout 120 build-cuda/tests/moretree_tests --gtest_filter='CudaGraphs*:CudaStreams*:CrossVersion*:GraspWindow*' 2>&1 | tail -12 ;;
    t16ra0) SRCH_METHOD=mcts srch t16ra0 16 --set search.rollout_ahead=0 --pending 2 ;;
    t16p1) srch t16p1 16 "${CL[@]}" --pending 1 ;;
    t16p2) srch t16p2 16 --pending 2 ;;
    t16p4) TMO=150 srch t16p4 16 --pending 4 ;;
    t16cl) srch t16cl 16 "${CL[@]}" --pending 2 ;;
    t16s2) srch t16s2 16 "${CL[@]}" --server-threads 2 ;;
    t16prof) SRCH_METHOD=${METHOD:-mcts,more} srch t16prof 16 --set nets.profile=true --pending 2 ;;
    t1prof) srch t1prof 1 --set nets.profile=true ;;
    t16w0) srch t16w0 16 "${W0[@]}" --pending 2 ;;
    t1w0) srch t1w0 1 "${W0[@]}" ;;
    t16ppn) SRCH_METHOD=more srch t16ppn 16 --ppn tests/nets/data/host_ppn.pt --pending 2 ;;
    t16mw25|t16mw0) mw=$([ $spec = t16mw25 ] && echo 0.25 || echo 0); srch $spec 16 --set server.max_wait_ms=$mw --pending 2 ;;
    t16g) srch t16g 16 --set nets.cuda_graphs=true --pending 2 ;;
    t1g) srch t1g 1 --set nets.cuda_graphs=true ;;
    prof25g) timeout 100 $B bench nets --device cuda --width 0.25 --batch 1,8,32 --precision fp16 --profile --set nets.cuda_graphs=true --out $OUT/prof25g.json 2>&1 | tail -8 ;;
    t1cl) srch t1cl 1 "${CL[@]}" ;;
    prof25) for cl in 0 1; do timeout 100 $B bench nets --device cuda --width 0.25 --batch 1,8,32 --precision fp16 --profile --set nets.channels_last=$cl --out $OUT/prof25_cl$cl.json 2>&1 | tail -8; done ;;
    nets1cl) timeout 150 $B bench nets --device cuda --width 1.0 --batch 16,64,256 --precision fp16 --set nets.channels_last=1 --out $OUT/nets1cl.json 2>&1 | tail -8 ;;
    nets25) timeout 120 $B bench nets --device cuda --width 0.25 --batch 1,4,16,64 --precision fp16 --out $OUT/nets25.json 2>&1 | tail -8 ;;
    kgtest) timeout 200 build-cuda/tests/moretree_tests --gtest_filter='ImageOps*:*GatingPaths*:*ImageKernels*:CudaGraphs*:TrainSteps*' 2>&1 | tee $OUT/kgtest.txt | tail -25 ;;
    ppnprobe) # train ppn's steps a second on session 18's records: torch::optim::Adam's loop at the
      # paper's batch 8 against the fused step at batches 8, 32 and 64 (stage 1 only, 15 s each,
      # nothing held out)
      [ -d runs/mcts ] || { mkdir -p runs && tar xzf offline/mcts.tgz -C runs; }
      for ab in ${PROBE:-loop:8 fused:8 fused:32 fused:64}; do
        timeout 120 $B train ppn --data runs/mcts --out /tmp/probe.pt --device cuda --stages 1 --holdout 0 \
          --minutes ${PROBE_MIN:-0.25} --adam ${ab%%:*} --batch ${ab##*:} 2>&1 | grep "^train ppn: stage" | sed "s|^|$ab |" | tee -a $OUT/ppnprobe.txt
      done ;;
    ksan) CS=$(command -v compute-sanitizer || echo /usr/local/cuda/bin/compute-sanitizer)
          for tool in memcheck racecheck; do timeout ${KSAN_TMO:-150} $CS --tool $tool --error-exitcode 9 build-cuda/tests/moretree_tests --gtest_filter='ImageOpsCuda*' > $OUT/ksan_$tool.txt 2>&1; echo "compute-sanitizer $tool: rc=$?"; tail -4 $OUT/ksan_$tool.txt; done ;;
    kbench) timeout 200 $B bench kernels --device cuda --batch 1,16,64,256 --out $OUT/kbench.json 2>&1 | tee $OUT/kbench.txt ;;
    t16kr) srch t16kr 16 --set nets.image_kernels=2 --set nets.render_states=true ;;
    t1kr) srch t1kr 1 --set nets.image_kernels=2 --set nets.render_states=true ;;
    t16k) srch t16k 16 --set nets.image_kernels=2 ;;
    t1k) srch t1k 1 --set nets.image_kernels=2 ;;
    t16c) srch t16c 16 --set nets.image_kernels=0 ;;
    t1c) srch t1c 1 --set nets.image_kernels=0 ;;
    t16je) LD_PRELOAD=$JE srch t16je 16 ;;
    t1je) LD_PRELOAD=$JE srch t1je 1 ;;
    t16gt) GLIBC_TUNABLES=$GT srch t16gt 16 ;;
    t1gt) GLIBC_TUNABLES=$GT srch t1gt 1 ;;
    nets1) timeout 150 $B bench nets --device cuda --width 1.0 --batch 1,4,16,64,256 --precision fp16,bf16 --out $OUT/nets1.json 2>&1 | tail -14 ;;
  esac
  echo "== $spec done at $(( $(date +%s) - T0 )) s"
done
