#!/usr/bin/env bash
# Builds the request fuzzer (tests/fuzz; clang-14 with libFuzzer, ASan and
# UBSan) into build-fuzz/ and fuzzes it for SECONDS (default 600).
#
# Usage: scripts/fuzz.sh [SECONDS] [LIBFUZZER_FLAG...]
#
# The run starts from a copy of the committed seed corpus tests/fuzz/corpus,
# which it never modifies. Environment:
#   FUZZ_BUILD_DIR   build directory (default build-fuzz)
#   FUZZ_ARTIFACTS   where a crashing input is saved (default
#                    $FUZZ_BUILD_DIR/artifacts)
#   FUZZ_KEEP_CORPUS a directory to keep the grown corpus in (default: the
#                    copy is deleted); add new finds to the committed corpus
#                    with solve_request_fuzzer -merge=1 tests/fuzz/corpus DIR
#
# Exits 0 when nothing was found. On a finding it exits non-zero and prints
# the saved input; replay it with
#   build-fuzz/tests/fuzz/solve_request_fuzzer FILE
# (and consider committing it to tests/fuzz/corpus as a regression input).
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=${1:-600}
shift || true
if ! [[ $seconds =~ ^[0-9]+$ ]] || ((seconds == 0)); then
  echo "usage: scripts/fuzz.sh [SECONDS] [LIBFUZZER_FLAG...]" >&2
  exit 2
fi
build_dir=${FUZZ_BUILD_DIR:-build-fuzz}
artifacts=${FUZZ_ARTIFACTS:-$build_dir/artifacts}

scripts/setup.sh build fuzz
cmake --preset fuzz -B "$build_dir" >/dev/null
cmake --build "$build_dir" --target solve_request_fuzzer --parallel "$(nproc)"

corpus=$(mktemp -d "${TMPDIR:-/tmp}/ik-fuzz-corpus.XXXXXX")
log=$(mktemp "${TMPDIR:-/tmp}/ik-fuzz-log.XXXXXX")
cleanup() {
  if [[ -n ${FUZZ_KEEP_CORPUS:-} ]]; then
    mkdir -p "$FUZZ_KEEP_CORPUS"
    cp -a "$corpus"/. "$FUZZ_KEEP_CORPUS"/
  fi
  rm -rf "$corpus" "$log"
}
trap cleanup EXIT
cp tests/fuzz/corpus/* "$corpus"/
mkdir -p "$artifacts"

# -max_len lets a batch grow past the kernel's 256-target chunks;
# -rss_limit_mb bounds ASan's appetite on a shared 2-core machine.
# libFuzzer's own log (a line per new input, then a long recommended
# dictionary) goes to a file; only its milestones are echoed, and the whole
# tail on a finding, so that CI logs keep what matters.
status=0
"$build_dir/tests/fuzz/solve_request_fuzzer" \
  -max_total_time="$seconds" -rss_limit_mb=2048 -max_len=8192 -timeout=25 \
  -dict=tests/fuzz/solve_request.dict -artifact_prefix="$artifacts/" \
  -print_final_stats=1 "$@" "$corpus" >"$log" 2>&1 || status=$?
grep -E '^(#[0-9]+[[:space:]]+(INITED|DONE)|stat::|INFO: (Seed|Loaded|-max_len))' \
  "$log" || true

runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log")
if ((status != 0)); then
  tail -n 150 "$log" >&2
  echo "fuzz: FOUND A BUG (exit $status); input saved as:" >&2
  grep -E '^(artifact_prefix|Test unit written)' "$log" >&2 || true
  exit "$status"
fi
echo "fuzz: ${runs:-?} executions in ${seconds}s (${rate:-?}/s), nothing found"
