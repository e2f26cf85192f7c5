#!/usr/bin/env bash
# Downloads (does not install) the Debian packages the build needs on an offline CUDA host
# into offline/debs (ignored by git). The CUDA host brings its own LibTorch, CUDA and compiler.
# Run on the Debian 12 development machine; see docs/cuda-host.md.
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p offline/debs
cd offline/debs
PACKAGES=(
  libbullet-dev libbullet3.24
  libeigen3-dev nlohmann-json3-dev libcxxopts-dev
  libspdlog-dev libspdlog1.10 libfmt-dev libfmt9
  libopencv-dev libopencv-core-dev libopencv-core406 libopencv-imgproc-dev libopencv-imgproc406
  libopencv-calib3d-dev libopencv-calib3d406 libopencv-features2d-dev libopencv-features2d406
  libopencv-flann-dev libopencv-flann406
  libtbb12 libblas3 liblapack3 libgfortran5 libglx0 libglvnd0 libx11-6 libxcb1 libxau6
  libxdmcp6 libbsd0 libmd0
  libpng-dev libpng16-16 zlib1g-dev libsqlite3-dev libsqlite3-0
  libgtest-dev googletest
  libjemalloc2
)
apt-get download "${PACKAGES[@]}"
echo "bundle: $(ls *.deb | wc -l) packages, $(du -sh . | cut -f1) in offline/debs"
