#!/usr/bin/env bash
# Builds ikd and its peers in Release and measures every performance goal
# (BENCHMARKS.md) as a ratio to a peer built, started and measured in the
# same run, alternating: each ratio is the median of BENCH_PAIRS (>= 5)
# ikd/peer pairs, printed with its min and max. Peers: a textbook
# law-of-cosines solve (bench/solver_bench.cc), Orocos KDL's LMA solver, a
# bare callback-API server and a synchronous-API server doing the same maths
# (bench/bare_ikd.cc, bench/sync_ikd.cc), and the transport's limit for
# SolveBatch (bare_ikd --precomputed-batch). Also verification speed and
# server memory idle and across a soak, which have absolute goals. Prints one
# table, every figure beside its goal.
#
#   scripts/bench.sh                       # ~7 minutes after the build
#   BENCH_PAIRS=7 BENCH_SOAK_SECONDS=10 scripts/bench.sh
#
# Servers bind to 127.0.0.1 only; every load is bounded in count and time.
set -euo pipefail
cd "$(dirname "$0")/.."
PAIRS=${BENCH_PAIRS:-5}
SOAK_SECONDS=${BENCH_SOAK_SECONDS:-30}
BUILD_DIR=${BENCH_BUILD_DIR:-build-release}
OUT=${BENCH_OUT:-$BUILD_DIR/bench-results}
H2_REQUESTS=${BENCH_H2LOAD_REQUESTS:-100000}
LOAD_SECONDS=${BENCH_LOAD_SECONDS:-3}
BATCH_SIZE=10000
((PAIRS >= 5)) || { echo "bench: BENCH_PAIRS must be >= 5" >&2; exit 2; }

scripts/setup.sh build bench

PRESET=release BUILD_DIR=$BUILD_DIR scripts/build.sh >/dev/null
rm -rf "$OUT"
mkdir -p "$OUT"
IK=$BUILD_DIR/client/ik

# start_server NAME COMMAND...: starts a server on 127.0.0.1:0, waits for its
# "listening grpc=HOST:PORT" line and sets ADDR[NAME] and PID[NAME].
declare -A ADDR PID
start_server() {
  local name=$1
  shift
  "$@" 2>"$OUT/$name.log" &
  PID[$name]=$!
  for _ in $(seq 200); do
    grep -q "listening grpc=" "$OUT/$name.log" 2>/dev/null && break
    sleep 0.05
  done
  ADDR[$name]=$(grep -o 'grpc=[^ ]*' "$OUT/$name.log" | head -1 | cut -d= -f2)
  [[ -n ${ADDR[$name]} ]] || { echo "bench: $name did not start" >&2; exit 1; }
}
stop_servers() {
  local name
  for name in "${!PID[@]}"; do
    kill -TERM "${PID[$name]}" 2>/dev/null && wait "${PID[$name]}" 2>/dev/null || true
  done
  PID=()
}
trap stop_servers EXIT
rss_kb() { awk '/VmRSS/ {print $2}' "/proc/$1/status"; }
metric() {  # metric NAME_WITH_LABELS -> ikd's value (0 if absent)
  curl -s "http://$METRICS/metrics" | awk -v n="$1" '$1 == n {v = $2} END {print v + 0}'
}
load() {  # load NAME OUT_FILE ik-load-arguments...
  local name=$1 file=$2
  shift 2
  "$IK" load --server "${ADDR[$name]}" "$@" >"$file"
}

echo "bench: solver benchmarks, $PAIRS runs" >&2
for i in $(seq "$PAIRS"); do
  "$BUILD_DIR/bench/solver_bench" --benchmark_min_time=0.3 \
    --benchmark_filter='BM_SolveScalar|BM_PlainLawOfCosines|BM_BatchKernel|BM_KdlLma' \
    --benchmark_format=json --benchmark_out="$OUT/solver.$i.json" \
    --benchmark_out_format=json >/dev/null
done

start_ikd_server() {
  start_server ikd "$BUILD_DIR/server/ikd" --listen 127.0.0.1:0 \
    --metrics-listen 127.0.0.1:0 --http-listen ""
  METRICS=$(grep -o 'metrics=[^ ]*' "$OUT/ikd.log" | cut -d= -f2)
}
start_ikd_server
start_server bare "$BUILD_DIR/bench/bare_ikd" --listen 127.0.0.1:0
start_server sync "$BUILD_DIR/bench/sync_ikd" --listen 127.0.0.1:0
start_server transport "$BUILD_DIR/bench/bare_ikd" --listen 127.0.0.1:0 \
  --precomputed-batch "$BATCH_SIZE"
sleep 1
IDLE_RSS_KB=$(rss_kb "${PID[ikd]}")

# Latency first, while the servers have seen no load.
echo "bench: unloaded unary latency, ikd and bare alternating" >&2
for i in $(seq "$PAIRS"); do
  for name in ikd bare; do
    load "$name" "$OUT/latency.$name.$i.txt" --rpc solve --concurrency 1 \
      --duration "${LOAD_SECONDS}s"
  done
done

echo "bench: unary Solve with h2load -c16 -m16 -t1, ikd, bare, sync rotating" >&2
printf 'limb { upper_length: 104 lower_length: 185 }\ntarget { x: 150 y: 160 }\n' |
  protoc --encode=ik.v1.SolveRequest -I proto proto/ik/v1/ik.proto \
    >"$OUT/solve_request.bin"
# gRPC framing: 1 byte (uncompressed), 4-byte big-endian length, message.
python3 - "$OUT/solve_request.bin" "$OUT/solve_body.bin" <<'PY'
import struct, sys
message = open(sys.argv[1], "rb").read()
open(sys.argv[2], "wb").write(b"\0" + struct.pack(">I", len(message)) + message)
PY
ok_before=$(metric 'ik_rpc_requests_total{code="ok",method="solve"}')
names=(ikd bare sync)
for i in $(seq "$PAIRS"); do
  for k in 0 1 2; do
    name=${names[$(((i + k) % 3))]}
    h2load -n "$H2_REQUESTS" -c 16 -m 16 -t 1 \
      -H 'content-type: application/grpc' -H 'te: trailers' \
      -d "$OUT/solve_body.bin" "http://${ADDR[$name]}/ik.v1.IkService/Solve" \
      >"$OUT/h2load.$name.$i.txt"
  done
done
ok_after=$(metric 'ik_rpc_requests_total{code="ok",method="solve"}')
H2_GRPC_ERRORS=$((PAIRS * H2_REQUESTS - (ok_after - ok_before)))

echo "bench: SolveBatch of $BATCH_SIZE targets, ikd and the transport's limit," \
  "then ikd's angles-only answer (answer_fields)" >&2
for i in $(seq "$PAIRS"); do
  for name in ikd transport; do
    load "$name" "$OUT/batch.$name.$i.txt" --rpc batch \
      --batch-size "$BATCH_SIZE" --concurrency 2 --duration "${LOAD_SECONDS}s"
  done
  load ikd "$OUT/batch.ikd_angles.$i.txt" --rpc batch --answer-fields angles \
    --batch-size "$BATCH_SIZE" --concurrency 2 --duration "${LOAD_SECONDS}s"
done

echo "bench: SolveStream with 1 and 16 streams, ikd and bare" >&2
for streams in 1 16; do
  for i in $(seq "$PAIRS"); do
    for name in ikd bare; do
      load "$name" "$OUT/stream$streams.$name.$i.txt" --rpc stream \
        --concurrency "$streams" --duration "${LOAD_SECONDS}s"
    done
  done
done

echo "bench: ${SOAK_SECONDS}s soak for memory" >&2
SOAK_START_RSS_KB=$(rss_kb "${PID[ikd]}")
load ikd "$OUT/soak.txt" --rpc solve --concurrency 8 \
  --duration "${SOAK_SECONDS}s" &
soak_pid=$!
sleep "$((SOAK_SECONDS / 2))"
SOAK_MID_RSS_KB=$(rss_kb "${PID[ikd]}")
wait "$soak_pid"
SOAK_END_RSS_KB=$(rss_kb "${PID[ikd]}")
stop_servers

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

python3 - "$OUT" "$PAIRS" "$IDLE_RSS_KB" "$SOAK_START_RSS_KB" "$SOAK_MID_RSS_KB" \
  "$SOAK_END_RSS_KB" "$H2_GRPC_ERRORS" "$VERIFY_LINE" "$VERIFY_MIXED_LINE" \
  "$SOAK_SECONDS" <<'PY'
import json, re, statistics, sys
(out, pairs, idle, soak0, soak_mid, soak1, h2_err, verify, verify_mixed,
 soak_s) = sys.argv[1:]
pairs = int(pairs)
runs = range(1, pairs + 1)

def solver(i):
    data = json.load(open(f"{out}/solver.{i}.json"))["benchmarks"]
    return {b["name"]: b for b in data if not b.get("error_occurred")}
def rate(bench, prefix):
    return next((b["items_per_second"] for n, b in bench.items()
                 if n.startswith(prefix)), 0.0)
def load(path):
    text = open(path).read()
    lat = {k: int(v) for k, v in re.findall(r"(p50|p90|p99\.9|p99|max)=(\d+)", text)}
    return {"calls": float(re.search(r"calls/s:\s+([\d.]+)", text).group(1)),
            "targets": float(re.search(r"targets/s:\s+([\d.]+)", text).group(1)),
            "errors": int(re.search(r"errors:\s+(\d+)", text).group(1)), **lat}
def h2load(path):
    text = open(path).read()
    return float(re.search(r"finished in [\d.]+\w*, ([\d.]+) req/s", text).group(1))

rows = []
def fmt(value, unit):
    if unit == "ns":
        return f"{value:.0f} ns"
    if unit == "us":
        return f"{value:.0f} us"
    if unit == "M/s":
        return f"{value / 1e6:.2f} M/s"
    if unit == "k/s":
        return f"{value / 1e3:.1f} k/s"
    return f"{value:.3g}"
def paired(what, goal, unit, ours, peer_name, theirs, ratio_of, ok):
    """ours/theirs: per-pair figures; ratio_of(o, t) -> ratio; ok(ratio)."""
    ratios = [ratio_of(o, t) for o, t in zip(ours, theirs)]
    r = statistics.median(ratios)
    rows.append((what, goal, fmt(statistics.median(ours), unit),
                 f"{peer_name} {fmt(statistics.median(theirs), unit)}",
                 f"{r:.3g} [{min(ratios):.3g}-{max(ratios):.3g}]",
                 "" if ok is None else ("yes" if ok(r) else "NO")))
def single(what, goal, value, ok):
    rows.append((what, goal, value, "-", "-", "yes" if ok else "NO"))

s = [solver(i) for i in runs]
ns = lambda b, p: 1e9 / rate(b, p)
ik_ns = [ns(b, "BM_SolveScalar") for b in s]
paired("single solve (both poses), time vs textbook single pose + FK",
       "<= 1.1x", "ns", ik_ns, "law of cosines", [ns(b, "BM_PlainLawOfCosines") for b in s],
       lambda o, t: o / t, lambda r: r <= 1.1)
if all("BM_KdlLma" in b for b in s):
    paired("single solve, KDL LMA time / ikd's", "(report; ~100x)", "ns", ik_ns,
           "KDL LMA", [ns(b, "BM_KdlLma") for b in s], lambda o, t: t / o, None)
    best = [max(rate(b, f"BM_BatchKernel/{k}/") for k in range(3)) for b in s]
    paired("batch kernel, one core (best ISA) vs KDL LMA", ">= 1000x", "M/s",
           best, "KDL LMA", [rate(b, "BM_KdlLma") for b in s],
           lambda o, t: o / t, lambda r: r >= 1000)
for k, isa in ((1, "AVX2"), (2, "AVX-512")):
    values = [rate(b, f"BM_BatchKernel/{k}/") for b in s]
    if all(values):
        single(f"batch kernel, one core, {isa}", "(report)",
               fmt(statistics.median(values), "M/s"), True)
best_full = [max(rate(b, f"BM_BatchKernel/{k}/") for k in range(3)) for b in s]
best_angles = [max(rate(b, f"BM_BatchKernelAnglesOnly/{k}/") for k in range(3))
               for b in s]
paired("batch kernel, one core (best ISA), angles only vs full", "(report)",
       "M/s", best_angles, "full", best_full, lambda o, t: o / t, None)

h2 = {n: [h2load(f"{out}/h2load.{n}.{i}.txt") for i in runs] for n in ("ikd", "bare", "sync")}
paired(f"unary Solve, h2load -c16 -m16 -t1 ({h2_err} ikd gRPC errors)",
       ">= 0.95 of bare", "k/s", h2["ikd"], "bare", h2["bare"],
       lambda o, t: o / t, lambda r: r >= 0.95 and int(h2_err) == 0)
paired("unary Solve, h2load, vs the synchronous API", "(report)", "k/s",
       h2["ikd"], "sync", h2["sync"], lambda o, t: o / t, None)

lat = {n: [load(f"{out}/latency.{n}.{i}.txt") for i in runs] for n in ("ikd", "bare")}
for q, goal, ok in (("p50", "<= 1.1x bare", lambda r: r <= 1.1),
                    ("p99", "(report)", None), ("p99.9", "(report)", None)):
    paired(f"unloaded unary latency {q} (ik load -c1), time", goal, "us",
           [x[q] for x in lat["ikd"]], "bare", [x[q] for x in lat["bare"]],
           lambda o, t: o / max(t, 1), ok)

batch = {n: [load(f"{out}/batch.{n}.{i}.txt") for i in runs]
         for n in ("ikd", "transport", "ikd_angles")}
paired("SolveBatch 10k targets, ik load -c2, targets/s", ">= 0.8 of transport",
       "M/s", [x["targets"] for x in batch["ikd"]], "precomputed",
       [x["targets"] for x in batch["transport"]], lambda o, t: o / t,
       lambda r: r >= 0.8)
paired("SolveBatch 10k targets, angles only (answer_fields), targets/s",
       "(report)", "M/s", [x["targets"] for x in batch["ikd_angles"]],
       "full answer", [x["targets"] for x in batch["ikd"]],
       lambda o, t: o / t, None)
for streams in (1, 16):
    st = {n: [load(f"{out}/stream{streams}.{n}.{i}.txt") for i in runs] for n in ("ikd", "bare")}
    paired(f"SolveStream, {streams} stream(s), answers/s", ">= 0.9 of bare",
           "k/s", [x["targets"] for x in st["ikd"]], "bare",
           [x["targets"] for x in st["bare"]], lambda o, t: o / t,
           lambda r: r >= 0.9)

load_errors = sum(x["errors"] for group in (lat, batch) for v in group.values() for x in v)
if verify != "not built":
    seconds, rc = verify.split()
    per_case = float(seconds) / 100000 * 1e6
    verdict = "all pass" if rc == "0" else f"ik-verify exit {rc}"
    single("verification, 100k random planar cases", "<= 5 s (both cores)",
           f"{seconds} s, {per_case:.0f} us/case, {verdict}",
           float(seconds) <= 5 and rc == "0")
    seconds, rc = verify_mixed.split()
    cases = int(re.search(r"ik-verify: (\d+) cases", open(f"{out}/verify_mixed.txt").read()).group(1))
    verdict = "all pass" if rc == "0" else f"ik-verify exit {rc}"
    single(f"verification, {cases} mixed cases", "(report)",
           f"{seconds} s, {float(seconds) / cases * 1e6:.0f} us/case, {verdict}", rc == "0")
single("server RSS idle", "<= 40 MB", f"{int(idle)/1024:.1f} MB", int(idle) <= 40 * 1024)
soak_err = load(f"{out}/soak.txt")["errors"]
growth = (int(soak1) - int(soak_mid)) / 1024
single(f"server RSS across a {soak_s} s load", "flat",
       f"{int(soak0)/1024:.1f} -> {int(soak_mid)/1024:.1f} -> {int(soak1)/1024:.1f} MB ({soak_err} errors)",
       growth <= 2 and soak_err == 0)
single("ik load errors (latency, batch runs)", "0", str(load_errors), load_errors == 0)

head = ("what", "goal", "ikd (median)", "peer (median)", f"ratio, median [min-max] of {pairs}", "met")
w = [max(len(r[i]) for r in rows + [head]) for i in range(len(head))]
line = lambda r: "| " + " | ".join(r[i].ljust(w[i]) for i in range(len(head))) + " |"
print(line(head))
print("|" + "|".join("-" * (x + 2) for x in w) + "|")
for r in rows:
    print(line(r))
PY
