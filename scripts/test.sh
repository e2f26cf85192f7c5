#!/usr/bin/env bash
# Sets up (idempotent) and runs the whole test suite with ctest.
#   scripts/test.sh [ctest flags...]    e.g. scripts/test.sh -L slow, -LE slow
set -euo pipefail
cd "$(dirname "$0")/.."
# What only the tests need: executing an exported notebook (installed before the build is
# configured, so that CMake finds jupyter and registers that test).
EXTRA_PACKAGES="jupyter-nbconvert python3-nbformat python3-pandas python3-matplotlib python3-ipykernel" \
  bash scripts/setup.sh
ctest --test-dir build --output-on-failure --parallel "$(nproc)" "$@"
