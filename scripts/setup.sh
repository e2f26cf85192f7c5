#!/usr/bin/env bash
# Installs the Debian 12 packages the build needs (idempotent: apt runs only when one is
# missing), then configures and builds moretree in Release into ./build.
#   [EXTRA_PACKAGES="p q"] scripts/setup.sh [--no-build] [extra cmake -D flags...]
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake ninja-build git
  libbullet-dev            # physics
  libeigen3-dev            # small linear algebra
  libopencv-core-dev libopencv-imgproc-dev   # image processing
  libopencv-calib3d-dev    # checkerboard corners (camera calibration)
  libpng-dev               # PNG files
  libsqlite3-dev           # study databases
  libopenmpi-dev openmpi-bin   # distributed sweeps (mpirun)
  gnuplot-nox              # figures (moretree export)
  libcxxopts-dev           # command line
  nlohmann-json3-dev       # configuration and result files
  libspdlog-dev            # logging
  libtorch-dev             # networks (CPU LibTorch 1.13 on Debian)
  libgtest-dev             # tests
)

# EXTRA_PACKAGES (space-separated): more to install the same way (scripts/test.sh's).
read -r -a extra <<< "${EXTRA_PACKAGES:-}"
PACKAGES+=("${extra[@]}")
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}"
else
  echo "setup: all Debian packages present"
fi

build=1
if [ "${1:-}" = "--no-build" ]; then build=0; shift; fi
if [ $build -eq 1 ]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "$@"
  cmake --build build --parallel "$(nproc)"
  echo "setup: built build/moretree"
fi
