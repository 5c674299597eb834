#!/usr/bin/env bash
# Configures and builds ikd with a CMake preset (CMakePresets.json), using
# every core. Environment: PRESET (default normal), BUILD_DIR (default the
# preset's: build/ for normal, build-PRESET/ for the others), BUILD_TYPE (a
# CMAKE_BUILD_TYPE other than the preset's). Extra arguments go to cmake's
# configure step.
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${PRESET:-normal}
if [[ $preset == normal ]]; then default_dir=build; else default_dir=build-$preset; fi
build_dir=${BUILD_DIR:-$default_dir}
args=(--preset "$preset" -B "$build_dir")
[[ -n ${BUILD_TYPE:-} ]] && args+=(-DCMAKE_BUILD_TYPE="$BUILD_TYPE")
cmake "${args[@]}" "$@"
cmake --build "$build_dir" --parallel "$(nproc)"
