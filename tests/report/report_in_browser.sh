#!/usr/bin/env bash
# voxplore-sim report's report.html as a person sees it, in Debian's chromium (headless, driven
# by playwright-core from tests/report/node_modules, installed by scripts/install-deps.sh):
# report_in_browser.mjs writes a fixture campaign, runs `voxplore-sim report` over it, opens
# the page from file:// and checks the tables, the figures and the sorting; its screenshot
# (report.png) stays in WORK_DIR.
#
#   report_in_browser.sh VOXPLORE_SIM NODE WORK_DIR
#
# Exits 77 (skipped, saying why) when Node.js or chromium cannot start on this machine (a
# missing chromium or npm package is a failure: scripts/install-deps.sh installs them).
set -euo pipefail
sim="$1"
node="$2"
work="$3"
here="$(cd "$(dirname "$0")" && pwd)"
chromium="${VOXPLORE_CHROMIUM:-/usr/bin/chromium}"
if ! version="$("$node" --version 2>&1)"; then
  echo "SKIP: Node.js ('$node') cannot start: ${version:-not found}; scripts/install-deps.sh installs it"
  exit 77
fi
if [ ! -x "$chromium" ]; then
  # scripts/install-deps.sh installs it: missing is a broken setup, not a machine's limit.
  echo "FAIL: no chromium at $chromium (run scripts/install-deps.sh, or set VOXPLORE_CHROMIUM)" >&2
  exit 1
fi
if [ ! -d "$here/node_modules/playwright-core" ]; then
  echo "FAIL: the npm packages are missing in $here/node_modules: run scripts/install-deps.sh" >&2
  exit 1
fi
rm -rf "$work"
mkdir -p "$work"
exec "$node" "$here/report_in_browser.mjs" "$sim" "$chromium" "$work"
