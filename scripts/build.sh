#!/usr/bin/env bash
# Configures and builds ikd with a CMake preset (CMakePresets.json), using
# every core, into the preset's binaryDir. Environment: PRESET (default
# normal), BUILD_DIR (another build directory), BUILD_TYPE (a
# CMAKE_BUILD_TYPE other than the preset's). Extra arguments go to cmake's
# configure step.
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${PRESET:-normal}
configure=(--preset "$preset")
[[ -n ${BUILD_DIR:-} ]] && configure+=(-B "$BUILD_DIR")
[[ -n ${BUILD_TYPE:-} ]] && configure+=(-DCMAKE_BUILD_TYPE="$BUILD_TYPE")
cmake "${configure[@]}" "$@"
if [[ -n ${BUILD_DIR:-} ]]; then
  cmake --build "$BUILD_DIR" --parallel "$(nproc)"
else
  cmake --build --preset "$preset" --parallel "$(nproc)"
fi
