#!/usr/bin/env bash
# Quick start, part 1: install dependencies, build, and run ikd on the default
# loopback addresses (gRPC 127.0.0.1:50051, metrics 127.0.0.1:9464, HTTP/JSON
# gateway and playground http://127.0.0.1:8080/).
# Arguments are passed to ikd, e.g. scripts/run.sh --listen 127.0.0.1:6000.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build
scripts/build.sh >/dev/null
echo "run: build/client/ik solve --upper 104 --lower 185 --target 150,160" \
     "(in another shell), or open http://127.0.0.1:8080/ (the playground);" \
     "Ctrl-C stops ikd"
exec build/server/ikd "$@"
