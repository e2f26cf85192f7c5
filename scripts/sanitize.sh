#!/usr/bin/env bash
# Builds the tests with a sanitizer (CPU only) and runs them:
#   scripts/sanitize.sh asan     AddressSanitizer + UndefinedBehaviorSanitizer (build-asan)
#   scripts/sanitize.sh tsan     ThreadSanitizer (build-tsan)
#   scripts/sanitize.sh KIND engine   only the GoogleTest suites of the threaded parts (search,
#                                     batching server, transition cache, pool, recording); CI
#                                     runs `tsan engine` after the tests
#   scripts/sanitize.sh KIND robot    the controller emulator and its clients (threads, sockets)
#   scripts/sanitize.sh KIND kernels  the image kernels' CPU references and the evaluator's
#                                     kernel path (pointer arithmetic); CI runs `asan kernels`
# A clean build takes about 6 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
kind=${1:-asan}
scope=${2:-all}
case "$kind" in
  asan) flags="-fsanitize=address,undefined -fno-omit-frame-pointer"
        export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1} UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1} ;;
  tsan) flags="-fsanitize=thread"
        export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1} ;;
  *) echo "usage: scripts/sanitize.sh asan|tsan" >&2; exit 2 ;;
esac
bash scripts/setup.sh --no-build
cmake -S . -B "build-$kind" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMORE_CUDA=OFF \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags"
if [ "$scope" = engine ]; then
  cmake --build "build-$kind" --parallel "$(nproc)" --target moretree_tests
  "build-$kind/tests/moretree_tests" \
    --gtest_filter='Search*:BatchingServer*:TransitionCache*:SimPool*:Recording*:Formulas*:Tree*'
elif [ "$scope" = kernels ]; then
  cmake --build "build-$kind" --parallel "$(nproc)" --target moretree_tests
  # Address errors only: these tests run LibTorch, whose process-lifetime allocations (thread
  # pools, registries) the leak checker would report; the kernels allocate only tensors.
  opts=${ASAN_OPTIONS:-}
  ASAN_OPTIONS=${opts/detect_leaks=1/detect_leaks=0} \
    "build-$kind/tests/moretree_tests" --gtest_filter='ImageOps*:*GatingPaths*:*ImageKernels*'
elif [ "$scope" = robot ]; then
  cmake --build "build-$kind" --parallel "$(nproc)" --target moretree_tests
  "build-$kind/tests/moretree_tests" --gtest_filter='Emulator*:UrArm*:Clients*:Calibration*'
else
  cmake --build "build-$kind" --parallel "$(nproc)"
  ctest --test-dir "build-$kind" --output-on-failure --parallel "$(nproc)"
fi
