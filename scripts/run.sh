#!/usr/bin/env bash
# Quick start, part 1: install what the build needs (the `build` group of
# scripts/packages.txt), build ikd, ik, ik-verify and the playground (the
# `run` preset: optimised, no tests or benchmarks, into build/), and run ikd
# on the default loopback addresses (gRPC 127.0.0.1:50051, metrics
# 127.0.0.1:9464, HTTP/JSON gateway and playground http://127.0.0.1:8080/).
# Arguments are passed to ikd, e.g. scripts/run.sh --listen 127.0.0.1:6000.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build
echo "run.sh: building ikd, ik and ik-verify (the run preset, into build/)"
PRESET=run scripts/build.sh >/dev/null
cat <<EOF
run.sh: built
  build/server/ikd                 the service (running now; Ctrl-C stops it)
  build/client/ik                  the client, e.g. in another shell:
                                   build/client/ik solve --upper 104 --lower 185 --target 150,160
  build/verify_suite/ik-verify     the verifier
  http://127.0.0.1:8080/           the playground (with the default --http-listen)
  http://127.0.0.1:8080/rig.html   the rig playground (a three.js skeleton posed by SolveJoints)
EOF
exec build/server/ikd "$@"
