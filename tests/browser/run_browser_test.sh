#!/usr/bin/env bash
# CTest entry of a browser test (run_browser_test.sh TEST.mjs; default
# playground_test.mjs): finds Debian's Chromium (exit 77 = skipped when there
# is none), installs playwright-core from the committed package-lock.json
# when it is missing (npm ci; playwright-core never downloads a browser),
# then runs the test.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
TEST="${1:-playground_test.mjs}"
CHROMIUM="${IK_CHROMIUM:-/usr/bin/chromium}"
if [[ ! -x "$CHROMIUM" ]]; then
  echo "SKIP: no Chromium at $CHROMIUM (apt-get install chromium, or set" \
       "IK_CHROMIUM); $TEST did not run"
  exit 77
fi
if ! command -v node >/dev/null; then
  echo "FAIL: node is missing (scripts/setup.sh installs nodejs and npm)" >&2
  exit 1
fi
if [[ ! -f "$HERE/node_modules/playwright-core/package.json" ]]; then
  echo "browser test: npm ci in $HERE (playwright-core from package-lock.json)"
  (cd "$HERE" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 \
     npm ci --no-audit --no-fund --ignore-scripts)
fi
exec node "$HERE/$TEST"
