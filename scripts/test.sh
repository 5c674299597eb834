#!/usr/bin/env bash
# Quick start, part 2: install dependencies, build, and run every test
# (unit, service, process, metrics) with CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
ctest --test-dir "${BUILD_DIR:-build}" --output-on-failure --timeout 600 \
      --parallel "$(nproc)"
