#!/usr/bin/env bash
# Builds ikd in Release and measures it against its performance targets
# (BENCHMARKS.md), in one run on this machine: the solver benchmarks
# (scalar, batch kernel per instruction set, Orocos KDL's LMA solver on the
# same chain), unary Solve through ikd under h2load, unloaded latency and
# SolveBatch throughput with `ik load`, verification speed, and server memory
# idle and across a soak. Prints one table, every figure beside its target.
#
#   scripts/bench.sh            # full run (~3 minutes with a 60 s soak)
#   BENCH_SOAK_SECONDS=10 scripts/bench.sh
#
# Servers bind to 127.0.0.1 only; every load is bounded in count and time.
set -euo pipefail
cd "$(dirname "$0")/.."
SOAK_SECONDS=${BENCH_SOAK_SECONDS:-60}
BUILD_DIR=${BENCH_BUILD_DIR:-build-release}
OUT=${BENCH_OUT:-$BUILD_DIR/bench-results}

scripts/setup.sh build bench

BUILD_DIR=$BUILD_DIR BUILD_TYPE=${BENCH_BUILD_TYPE:-Release} scripts/build.sh -DIK_BUILD_TESTS=OFF \
  >/dev/null
mkdir -p "$OUT"
IKD=$BUILD_DIR/server/ikd
IK=$BUILD_DIR/client/ik

echo "bench: solver benchmarks" >&2
"$BUILD_DIR/bench/solver_bench" --benchmark_repetitions=3 \
  --benchmark_report_aggregates_only=true --benchmark_min_time=0.5 \
  --benchmark_format=json --benchmark_out="$OUT/solver.json" \
  --benchmark_out_format=json >/dev/null

IKD_PID=
start_ikd() {
  "$IKD" --listen 127.0.0.1:0 --metrics-listen 127.0.0.1:0 --http-listen "" "$@" \
    2>"$OUT/ikd.log" &
  IKD_PID=$!
  for _ in $(seq 200); do
    grep -q "ikd listening" "$OUT/ikd.log" 2>/dev/null && break
    sleep 0.05
  done
  GRPC=$(grep -o 'grpc=[^ ]*' "$OUT/ikd.log" | cut -d= -f2)
  METRICS=$(grep -o 'metrics=[^ ]*' "$OUT/ikd.log" | cut -d= -f2)
}
stop_ikd() {
  [[ -n $IKD_PID ]] && kill -TERM "$IKD_PID" 2>/dev/null &&
    wait "$IKD_PID" 2>/dev/null || true
  IKD_PID=
}
trap stop_ikd EXIT
rss_kb() { awk '/VmRSS/ {print $2}' "/proc/$1/status"; }
metric() {  # metric NAME_WITH_LABELS -> value (0 if absent)
  curl -s "http://$METRICS/metrics" | awk -v n="$1" '$1 == n {v = $2} END {print v + 0}'
}

start_ikd
sleep 1
IDLE_RSS_KB=$(rss_kb "$IKD_PID")

# Latency first, while ikd has seen no load at all.
echo "bench: unloaded unary latency" >&2
"$IK" load --server "$GRPC" --rpc solve --concurrency 1 --duration 5s \
  >"$OUT/latency.txt"
echo "bench: unary Solve with h2load -c16 -m16" >&2
printf 'limb { upper_length: 104 lower_length: 185 }\ntarget { x: 150 y: 160 }\n' |
  protoc --encode=ik.v1.SolveRequest -I proto proto/ik/v1/ik.proto \
    >"$OUT/solve_request.bin"
# gRPC framing: 1 byte (uncompressed), 4-byte big-endian length, message.
python3 - "$OUT/solve_request.bin" "$OUT/solve_body.bin" <<'PY'
import struct, sys
message = open(sys.argv[1], "rb").read()
open(sys.argv[2], "wb").write(b"\0" + struct.pack(">I", len(message)) + message)
PY
H2_REQUESTS=${BENCH_H2LOAD_REQUESTS:-300000}
ok_before=$(metric 'ik_rpc_requests_total{code="ok",method="solve"}')
h2load -n "$H2_REQUESTS" -c 16 -m 16 -t 2 \
  -H 'content-type: application/grpc' -H 'te: trailers' \
  -d "$OUT/solve_body.bin" "http://$GRPC/ik.v1.IkService/Solve" \
  >"$OUT/h2load.txt"
ok_after=$(metric 'ik_rpc_requests_total{code="ok",method="solve"}')
H2_RPS=$(awk '/finished in/ {print $4}' "$OUT/h2load.txt")
H2_GRPC_OK=$((ok_after - ok_before))
H2_GRPC_ERRORS=$((H2_REQUESTS - H2_GRPC_OK))

echo "bench: SolveBatch, 10k targets per call" >&2
"$IK" load --server "$GRPC" --rpc batch --batch-size 10000 --concurrency 2 \
  --duration 5s >"$OUT/batch.txt"

echo "bench: ${SOAK_SECONDS}s soak for memory" >&2
SOAK_START_RSS_KB=$(rss_kb "$IKD_PID")
"$IK" load --server "$GRPC" --rpc solve --concurrency 8 \
  --duration "${SOAK_SECONDS}s" >"$OUT/soak.txt" &
soak_pid=$!
sleep "$((SOAK_SECONDS / 2))"
SOAK_MID_RSS_KB=$(rss_kb "$IKD_PID")
wait "$soak_pid"
SOAK_END_RSS_KB=$(rss_kb "$IKD_PID")
stop_ikd

VERIFY_LINE="not built"
VERIFY_MIXED_LINE="not built"
# timed_verify OUT_FILE ARGS...: wall seconds and exit code ("4.21 0").
timed_verify() {
  local out=$1 start end rc=0
  shift
  start=$(date +%s.%N)
  "$BUILD_DIR/verify_suite/ik-verify" --in-process --quiet "$@" >"$out" 2>&1 || rc=$?
  end=$(date +%s.%N)
  python3 -c "print(f'{($end - $start):.2f} $rc')"
}
if [[ -x $BUILD_DIR/verify_suite/ik-verify ]]; then
  echo "bench: verification of 100k random planar cases, then 20k mixed" >&2
  VERIFY_LINE=$(timed_verify "$OUT/verify.txt" --no-catalogue --random 100000 \
                  --mix planar --seed 1)
  VERIFY_MIXED_LINE=$(timed_verify "$OUT/verify_mixed.txt" --random 20000 \
                        --seed 1)
fi

python3 - "$OUT" "$IDLE_RSS_KB" "$SOAK_START_RSS_KB" "$SOAK_MID_RSS_KB" \
  "$SOAK_END_RSS_KB" "$H2_RPS" "$H2_GRPC_OK" "$H2_GRPC_ERRORS" \
  "$VERIFY_LINE" "$VERIFY_MIXED_LINE" "$SOAK_SECONDS" <<'PY'
import json, re, sys
out, idle, soak0, soak_mid, soak1, h2_rps, h2_ok, h2_err, verify, verify_mixed, soak_s = sys.argv[1:]
bench = {b["name"]: b for b in json.load(open(f"{out}/solver.json"))["benchmarks"]
         if b.get("aggregate_name") == "median"}
def rate(prefix):
    for name, b in bench.items():
        if name.startswith(prefix):
            return b.get("items_per_second", 0.0), b
    return 0.0, None
def load(path):
    text = open(path).read()
    calls = float(re.search(r"calls/s:\s+([\d.]+)", text).group(1))
    targets = float(re.search(r"targets/s:\s+([\d.]+)", text).group(1))
    lat = dict(re.findall(r"(p50|p90|p99|max)=(\d+)", text))
    errors = int(re.search(r"errors:\s+(\d+)", text).group(1))
    return calls, targets, lat, errors
scalar, scalar_b = rate("BM_SolveScalar")
avx2, _ = rate("BM_BatchKernel/1/")
avx512, _ = rate("BM_BatchKernel/2/")
sse2, _ = rate("BM_BatchKernel/0/")
kdl, kdl_b = rate("BM_KdlLma")
best_batch = max(avx2, avx512, sse2)
_, _, lat, lat_err = load(f"{out}/latency.txt")
_, batch_targets, _, batch_err = load(f"{out}/batch.txt")
_, _, _, soak_err = load(f"{out}/soak.txt")
rows = []
def row(what, target, value, ok):
    rows.append((what, target, value, "yes" if ok else "NO"))
scalar_ns = 1e9 / scalar if scalar else float("inf")
row("batch solve, one core, AVX2 kernel", ">= 40 M targets/s", f"{avx2/1e6:.1f} M/s", avx2 >= 40e6)
row("batch solve, one core, best kernel", "(AVX-512 where present)", f"{best_batch/1e6:.1f} M/s (sse2 {sse2/1e6:.1f})", True)
row("single solve in process", "<= 50 ns", f"{scalar_ns:.0f} ns", scalar_ns <= 50)
if kdl:
    kdl_ns = 1e9 / kdl
    row("analytic vs KDL LMA, single", ">= 300x", f"{kdl_ns/scalar_ns:.0f}x (KDL {kdl_ns/1e3:.1f} us, worst miss {kdl_b['worst_miss']:.2g})", kdl_ns / scalar_ns >= 300)
    row("analytic vs KDL LMA, batch", ">= 1000x", f"{best_batch/kdl:.0f}x", best_batch / kdl >= 1000)
row("unary Solve via ikd, h2load -c16 -m16", ">= 50k calls/s, 0 gRPC errors", f"{float(h2_rps)/1e3:.1f}k/s, {h2_err} gRPC errors", float(h2_rps) >= 50e3 and int(h2_err) == 0)
row("unloaded unary latency (ik load -c1)", "p50 <= 80 us, p99 <= 250 us", f"p50 {lat['p50']} us, p99 {lat['p99']} us", int(lat['p50']) <= 80 and int(lat['p99']) <= 250 and lat_err == 0)
row("SolveBatch, 10k targets per call", ">= 10 M targets/s", f"{batch_targets/1e6:.1f} M/s ({batch_err} errors)", batch_targets >= 10e6 and batch_err == 0)
if verify != "not built":
    seconds, rc = verify.split()
    per_case = float(seconds) / 100000 * 1e6
    verdict = "all pass" if rc == "0" else f"ik-verify exit {rc}"
    row("verification, 100k random planar cases", "<= 5 s, <= 30 us/case (both cores)", f"{seconds} s, {per_case:.0f} us/case, {verdict}", float(seconds) <= 5 and per_case <= 30 and rc == "0")
    seconds, rc = verify_mixed.split()
    cases = int(re.search(r"ik-verify: (\d+) cases", open(f"{out}/verify_mixed.txt").read()).group(1))
    verdict = "all pass" if rc == "0" else f"ik-verify exit {rc}"
    row(f"verification, {cases} mixed cases (catalogues, limits, stretch, soften, 3D)", "(no target)", f"{seconds} s, {float(seconds) / cases * 1e6:.0f} us/case, {verdict}", rc == "0")
row("server RSS idle", "<= 40 MB", f"{int(idle)/1024:.1f} MB", int(idle) <= 40 * 1024)
growth = (int(soak1) - int(soak_mid)) / 1024
row(f"server RSS across a {soak_s} s load", "flat", f"{int(soak0)/1024:.1f} -> {int(soak_mid)/1024:.1f} -> {int(soak1)/1024:.1f} MB ({soak_err} errors)", growth <= 2)
w = [max(len(r[i]) for r in rows + [("what", "target", "measured", "met")]) for i in range(4)]
line = lambda r: "| " + " | ".join(r[i].ljust(w[i]) for i in range(4)) + " |"
print(line(("what", "target", "measured", "met")))
print("|" + "|".join("-" * (x + 2) for x in w) + "|")
for r in rows:
    print(line(r))
PY
