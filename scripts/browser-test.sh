#!/usr/bin/env bash
# The console in a real browser, run by ctest (BrowserConsole): Debian's chromium driven by
# puppeteer-core@22 from npm, installed into BUILD_DIR/browser-test/ on the first run. Skips
# (exit 77, which ctest reports as skipped) only where it cannot run: no chromium or no node.
#   scripts/browser-test.sh BUILD_DIR
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "$1" && pwd)
dir=$build/browser-test
if [[ ! -x /usr/bin/chromium ]] || ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  echo "browser test: SKIPPED: needs /usr/bin/chromium, node and npm (scripts/install-deps.sh installs them)"
  exit 77
fi
mkdir -p "$dir"
if [[ ! -d $dir/node_modules/puppeteer-core ]]; then
  # puppeteer-core: no browser download (Debian's chromium is used); 22 runs on Node 18 and 20.
  (cd "$dir" && npm install --no-audit --no-fund --loglevel=error puppeteer-core@22 >npm.log 2>&1) ||
    { echo "browser test: npm install puppeteer-core@22 failed:"; tail -20 "$dir/npm.log"; exit 1; }
fi
rm -rf "$dir/run"
PUPPETEER_DIR=$dir/node_modules node "$src/tests/browser/console_browser_test.mjs" \
  "$build/bin/planegrip" "$src/config/scenes/paper_box.yaml" "$dir/run"
cp "$dir/run/console.png" "$build/console.png"
