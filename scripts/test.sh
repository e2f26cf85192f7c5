#!/usr/bin/env bash
# Sets up (idempotent) and runs the whole test suite with ctest.
#   scripts/test.sh [ctest flags...]    e.g. scripts/test.sh -L slow, -LE slow
set -euo pipefail
cd "$(dirname "$0")/.."
# What only the tests need: executing an exported notebook (before the build is configured, so
# that CMake finds jupyter and registers that test).
TEST_PACKAGES=(jupyter-nbconvert python3-nbformat python3-pandas python3-matplotlib python3-ipykernel)
missing=()
for p in "${TEST_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "test: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}"
fi
bash scripts/setup.sh
ctest --test-dir build --output-on-failure --parallel "$(nproc)" "$@"
