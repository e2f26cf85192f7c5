#!/usr/bin/env bash
# Builds moretree with CUDA on an offline CUDA host (no package registry) and runs the tests.
# Needs offline/debs from scripts/bundle-offline.sh and a Python with PyTorch (its LibTorch).
#   scripts/cuda-host-build.sh [ctest flags...]
# Environment: PREFIX (default /tmp/more-prefix), BUILD (default build-cuda), CMAKE_ARGS
# (extra configure flags, e.g. -DMORE_SHARED_CASES=/path/to/cases), SKIP_TESTS (set: build only),
# TARGETS (build only these targets).
set -euo pipefail
cd "$(dirname "$0")/.."
PREFIX=${PREFIX:-/tmp/more-prefix}
BUILD=${BUILD:-build-cuda}
# A warm machine keeps the prefix of its first build: a later call may come without offline/debs
# (the device's 64 MiB carry limit) and rebuild against what is unpacked there.
if [ -d offline/debs ]; then
  mkdir -p "$PREFIX"
  for f in offline/debs/*.deb; do dpkg -x "$f" "$PREFIX"; done
elif [ ! -d "$PREFIX/usr/lib/x86_64-linux-gnu" ]; then
  echo "offline/debs missing and nothing unpacked in $PREFIX: run scripts/bundle-offline.sh first" >&2; exit 1
fi
LIB="$PREFIX/usr/lib/x86_64-linux-gnu"
# (--disable-new-dtags: an RPATH, unlike a RUNPATH, also serves the libraries' own
# dependencies, e.g. OpenCV's libGLX.)
# Debian's -dev symlinks are absolute (/usr/lib/...): point them into the prefix.
for l in "$LIB"/*.so; do
  t=$(readlink "$l" || true)
  case "$t" in /*) ln -sf "$PREFIX$t" "$l" ;; esac
done
TORCH=$(python3 -c 'import torch; print(torch.utils.cmake_prefix_path)')
export LD_LIBRARY_PATH="$LIB${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
GEN=(); command -v ninja >/dev/null && GEN=(-G Ninja)
cmake -S . -B "$BUILD" "${GEN[@]}" -DCMAKE_BUILD_TYPE=Release -DMORE_CUDA=ON \
  -DCMAKE_PREFIX_PATH="$TORCH;$PREFIX/usr" \
  -DCMAKE_LIBRARY_PATH="$LIB" \
  -DCMAKE_EXE_LINKER_FLAGS="-Wl,-rpath-link,$LIB -Wl,--disable-new-dtags -Wl,-rpath,$LIB" ${CMAKE_ARGS:-}
if [ -n "${TARGETS:-}" ]; then
  # Only these targets (ninja's names, e.g. nets/CMakeFiles/more_nets.dir/train_steps.cpp.o: one
  # file compiled against the host's LibTorch), no tests.
  cmake --build "$BUILD" --parallel "$(nproc)" --target $TARGETS
  exit 0
fi
cmake --build "$BUILD" --parallel "$(nproc)"
"$BUILD/moretree" info
[ -n "${SKIP_TESTS:-}" ] || ctest --test-dir "$BUILD" --output-on-failure --parallel "$(nproc)" "$@"
