#!/usr/bin/env bash
# Regenerates the fuzzer's seed corpus, corpus/, from the readable requests in
# corpus_src/: each file is the selector byte solve_request_fuzzer.cc expects
# followed by the text-format request encoded with protoc. solve_*.txtpb are
# SolveRequests (selector 0), batch_*.txtpb SolveBatchRequests (selector 1,
# or the value of a "# selector: N" line), solve3_*.txtpb Solve3Requests
# (selector 0xF0 = 240), batch3_*.txtpb Solve3BatchRequests (selector
# 0xF1 = 241, or a "# selector: N" line), joints_*.txtpb
# SolveJointsRequests (selector 0xF2 = 242) and rig_*.txtpb
# SolveJointsBatchRequests (selector 0xF4 = 244, or a "# selector: N"
# line). Files in corpus/ that no source
# names (inputs merged from a fuzz run) are left alone. Run from anywhere;
# commit the result.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
proto_dir="$here/../../proto"
out="$here/corpus"
mkdir -p "$out"

for src in "$here"/corpus_src/*.txtpb; do
  name="$(basename "$src" .txtpb)"
  case "$name" in
    solve_*) type=ik.v1.SolveRequest selector=0 ;;
    batch_*) type=ik.v1.SolveBatchRequest selector=1 ;;
    solve3_*) type=ik.v1.Solve3Request selector=240 ;;
    batch3_*) type=ik.v1.Solve3BatchRequest selector=241 ;;
    joints_*) type=ik.v1.SolveJointsRequest selector=242 ;;
    rig_*) type=ik.v1.SolveJointsBatchRequest selector=244 ;;
    *)
      echo "make_corpus: $src: name must start solve_, batch_, solve3_, batch3_, joints_ or rig_" >&2
      exit 1
      ;;
  esac
  if line="$(grep -m1 -E '^# selector: [0-9]+' "$src")"; then
    selector="$(sed -E 's/^# selector: ([0-9]+).*/\1/' <<<"$line")"
  fi
  {
    printf "\\x$(printf %02x "$selector")"
    protoc --encode="$type" -I "$proto_dir" "$proto_dir/ik/v1/ik.proto" <"$src"
  } >"$out/$name"
done
# Inputs no text file can express: no body at all, and bytes that are no
# valid message.
printf '\x00' >"$out/solve_empty"
printf '\x01\xff\xff\xff' >"$out/batch_garbage"
echo "make_corpus: wrote $(ls "$out" | wc -l) inputs to $out"
