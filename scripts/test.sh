#!/usr/bin/env bash
# Quick start, part 2: install dependencies, build, and run every test.
#
# Usage: scripts/test.sh [--quick]
#
# Phases, each a CMake preset (CMakePresets.json) in its own build directory:
#   normal  build/       the whole suite (unit, service, process, metrics,
#                        and lint.clang_format: scripts/check_format.sh)
#   asan    build-asan/  the whole suite again under ASan + UBSan
#   tsan    build-tsan/  the tests labelled "concurrency" under TSan
#   fuzz    build-fuzz/  a bounded run of the request fuzzer (scripts/fuzz.sh)
# All four run by default (and in CI). --quick (or IK_TEST_QUICK=1) runs only
# the normal phase, for a fast local loop.
# Every phase runs even when an earlier one fails; the closing lines are each
# phase's wall time and counts, then "N passed, N failed" over all phases
# (a phase that fails to build counts as one failure). Exit 0 only when
# nothing failed. The sanitizer phases read tests/lsan.supp and
# tests/tsan.supp (see docs/testing.md).
set -euo pipefail
cd "$(dirname "$0")/.."

quick=0
[[ ${IK_TEST_QUICK:-0} == 1 ]] && quick=1
for arg in "$@"; do
  case $arg in
    --quick) quick=1 ;;
    *) echo "usage: scripts/test.sh [--quick]" >&2; exit 2 ;;
  esac
done
# Seconds of bounded fuzzing in the full run.
fuzz_seconds=${IK_FUZZ_SECONDS:-60}

scripts/setup.sh

if [[ $quick == 1 ]]; then
  scripts/build.sh
  exec ctest --preset normal --parallel "$(nproc)"
fi

# Sanitizer settings for the build (gtest discovery runs the test binaries)
# and for the tests and the ikd/ik processes they start. Options the caller
# already set come last, so they win.
root=$PWD
export ASAN_OPTIONS="detect_leaks=1:quarantine_size_mb=16:check_initialization_order=1:strict_init_order=1:detect_stack_use_after_return=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
export LSAN_OPTIONS="suppressions=$root/tests/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
# ignore_noninstrumented_modules: malloc, free and memcpy called from inside
# the uninstrumented Debian libraries are not race-checked (see tests/tsan.supp).
export TSAN_OPTIONS="suppressions=$root/tests/tsan.supp:print_suppressions=0:ignore_noninstrumented_modules=1:second_deadlock_stack=1${TSAN_OPTIONS:+:$TSAN_OPTIONS}"

total_passed=0
total_failed=0
summary=()
failed_tests=()
log=$(mktemp "${TMPDIR:-/tmp}/ik-test.XXXXXX")
trap 'rm -f "$log"' EXIT

# record NAME START_SECONDS PASSED FAILED
record() {
  local elapsed=$((SECONDS - $2))
  summary+=("$(printf '%-7s %3dm%02ds  %4d passed, %d failed' "$1" \
               $((elapsed / 60)) $((elapsed % 60)) "$3" "$4")")
  total_passed=$((total_passed + $3))
  total_failed=$((total_failed + $4))
}

# run_ctest PRESET START: runs the preset's tests (CMakePresets.json: its
# build directory, timeout and label filter) and records ctest's own count
# ("N% tests passed, F tests failed out of T"); no test run is a failure.
run_ctest() {
  local name=$1 start=$2
  ctest --preset "$name" --parallel "$(nproc)" 2>&1 | tee "$log" || true
  local line
  line=$(grep -E '^[0-9]+% tests passed, [0-9]+ tests? failed out of [0-9]+' \
         "$log" | tail -n 1)
  if [[ -z $line ]]; then
    record "$name" "$start" 0 1
    return
  fi
  local failed total
  failed=$(sed -E 's/.* ([0-9]+) tests? failed.*/\1/' <<<"$line")
  total=$(sed -E 's/.* out of ([0-9]+).*/\1/' <<<"$line")
  record "$name" "$start" $((total - failed)) "$failed"
  # ctest's closing list ("  37 - Suite.Test (Failed)"), repeated in the
  # summary so that the names survive when only the end of a long log is kept.
  local test
  while IFS= read -r test; do
    failed_tests+=("$name: $test")
  done < <(sed -n '/^The following tests FAILED:/,$p' "$log" |
           grep -E '^[[:space:]]+[0-9]+ - ' | sed -E 's/^[[:space:]]+//')
}

# build_preset PRESET [TARGET...]: configures and builds the CMake preset
# (CMakePresets.json) in its own build directory, TARGETs (default all).
build_preset() {
  local preset=$1
  shift
  local targets=()
  for target in "$@"; do targets+=(--target "$target"); done
  cmake --preset "$preset" >/dev/null &&
    cmake --build --preset "$preset" --parallel "$(nproc)" "${targets[@]}"
}

echo "=== test.sh: normal build and suite (build/) ==="
start=$SECONDS
if build_preset normal; then
  run_ctest normal "$start"
else
  record normal "$start" 0 1
fi

echo "=== test.sh: ASan + UBSan build and suite (build-asan/) ==="
start=$SECONDS
if build_preset asan; then
  run_ctest asan "$start"
else
  record asan "$start" 0 1
fi

echo "=== test.sh: TSan build and concurrency tests (build-tsan/) ==="
start=$SECONDS
if build_preset tsan ik_concurrency_tests; then
  run_ctest tsan "$start"
else
  record tsan "$start" 0 1
fi

echo "=== test.sh: fuzzer build and ${fuzz_seconds}s fuzz run (build-fuzz/) ==="
start=$SECONDS
if scripts/fuzz.sh "$fuzz_seconds"; then
  record fuzz "$start" 1 0
else
  record fuzz "$start" 0 1
fi

echo "=== test.sh: summary (phase, wall time, counts) ==="
printf '%s\n' "${summary[@]}"
if ((${#failed_tests[@]})); then
  echo "failed tests:"
  printf '  %s\n' "${failed_tests[@]}"
fi
echo "$total_passed passed, $total_failed failed"
((total_failed == 0))
