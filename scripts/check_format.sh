#!/usr/bin/env bash
# Checks that every C++ source the repository tracks is formatted as the
# committed .clang-format says, with the clang-format version the project
# pins (Debian's clang-format-14: other versions format some constructs
# differently). Prints each misformatted place and exits 1; exit 0 when all
# are clean. Fix with: scripts/check_format.sh --fix
#
# Run by the test suite as lint.clang_format (tests/CMakeLists.txt).
set -euo pipefail
cd "$(dirname "$0")/.."
clang_format=${CLANG_FORMAT:-clang-format-14}
mapfile -t files < <(git ls-files '*.h' '*.cc' '*.cpp' '*.h.in')
if ((${#files[@]} == 0)); then
  echo "check_format.sh: no tracked C++ sources found (not a git checkout?)" >&2
  exit 2
fi
if [[ ${1:-} == --fix ]]; then
  exec "$clang_format" -i "${files[@]}"
fi
if "$clang_format" --dry-run -Werror "${files[@]}"; then
  echo "check_format.sh: ${#files[@]} files formatted as .clang-format says"
else
  echo "check_format.sh: misformatted (above); fix with scripts/check_format.sh --fix" >&2
  exit 1
fi
