#!/usr/bin/env bash
# Installs the Debian bookworm packages of the named groups of
# scripts/packages.txt (default: build test fuzz browser), and for the
# browser group the test's npm modules. Safe to re-run: installs only what is
# missing. Must run as root (or with sudo) when something is missing.
#
# Usage: scripts/setup.sh [GROUP...]     e.g. scripts/setup.sh build
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
list="$root/scripts/packages.txt"

groups=("$@")
((${#groups[@]})) || groups=(build test fuzz browser)
known=$(awk '!/^#/ && NF {print $1}' "$list" | sort -u | tr '\n' ' ')
for group in "${groups[@]}"; do
  if ! grep -qw -- "$group" <<<"$known"; then
    echo "setup: unknown group '$group' (scripts/packages.txt has: $known)" >&2
    exit 2
  fi
done

PACKAGES=()
for group in "${groups[@]}"; do
  while read -r package; do
    PACKAGES+=("$package")
  done < <(awk -v g="$group" '$1 == g {print $2}' "$list")
done
browser=0
for group in "${groups[@]}"; do [[ $group == browser ]] && browser=1; done
if ((browser)) && ! command -v npm >/dev/null; then
  PACKAGES+=(nodejs npm)
fi

# playwright-core at the version of tests/browser/package-lock.json; it never
# downloads a browser (the test uses /usr/bin/chromium).
install_browser_test_modules() {
  ((browser)) || return 0
  local dir="$root/tests/browser"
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
  echo "setup: all ${#PACKAGES[@]} packages of ${groups[*]} present"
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
