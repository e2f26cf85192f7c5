#!/usr/bin/env bash
# Sets up (idempotent) and runs the whole test suite with ctest.
#   scripts/test.sh [ctest flags...]    e.g. scripts/test.sh -L slow, -LE slow
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
ctest --test-dir build --output-on-failure --parallel "$(nproc)" "$@"
