#!/usr/bin/env bash
# Installs what ikd needs to build and test, from Debian bookworm packages.
# Safe to re-run: installs only what is missing. Must run as root (or with
# sudo) when something is missing.
set -euo pipefail

PACKAGES=(
  # Toolchain
  g++ cmake make pkg-config
  # Libraries (find_package in CMakeLists.txt)
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libcivetweb-dev
  libceres-dev prometheus-cpp-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  # Test tools: promtool (lints /metrics), python3 (parses the SVG report)
  prometheus python3
  # Fuzzing (scripts/fuzz.sh): clang with libFuzzer and its sanitizer runtimes
  clang-14 libclang-rt-14-dev
  # TLS tests: tests/make_test_certs.sh makes throwaway certificates
  openssl
  # Ecosystem tests (tests/ecosystem/): `docker-compose config` validates
  # docker/compose.yaml offline; the Python example client and reflection
  # tests use Debian's gRPC and protobuf for /usr/bin/python3 (stubs come
  # from protoc + grpc_python_plugin, already above; python3-grpc-tools is
  # 1.14 in bookworm, too old to match); PyYAML reads the compose, Grafana
  # provisioning and Kubernetes files
  docker-compose python3-grpcio python3-protobuf python3-yaml
  # Browser test (tests/browser/): the playground in Debian's Chromium
  chromium
)
# ... driven by playwright-core from npm (Debian's nodejs + npm, unless a
# node with npm is installed already).
if ! command -v npm >/dev/null; then
  PACKAGES+=(nodejs npm)
fi

# playwright-core at the version of tests/browser/package-lock.json; it never
# downloads a browser (the test uses /usr/bin/chromium).
install_browser_test_modules() {
  local dir
  dir="$(cd "$(dirname "$0")/.." && pwd)/tests/browser"
  if [[ ! -f "$dir/node_modules/playwright-core/package.json" ]]; then
    echo "setup: npm ci in tests/browser"
    (cd "$dir" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 \
       npm ci --no-audit --no-fund --ignore-scripts)
  fi
}

missing=()
for package in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null |
      grep -q "install ok installed"; then
    missing+=("$package")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "setup: all ${#PACKAGES[@]} packages present"
  install_browser_test_modules
  exit 0
fi

echo "setup: installing ${missing[*]}"
SUDO=()
if ((EUID != 0)); then
  if command -v sudo >/dev/null; then
    SUDO=(sudo)
  else
    echo "setup: run as root to install: apt-get install -y ${missing[*]}" >&2
    exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
"${SUDO[@]}" apt-get update -qq
"${SUDO[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
install_browser_test_modules
