#!/usr/bin/env bash
# Set-up of the report's browser test (crates/cli/tests/report.rs): Debian's Chromium and the
# pinned playwright-core (package-lock.json) that drives it. .ci/run calls this; run it by hand
# to make the test run rather than skip outside CI.
set -euo pipefail
cd "$(dirname "$0")"
if ! command -v chromium >/dev/null 2>&1; then
  echo "== installing Debian's chromium (the report test renders the page in it)"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  ($SUDO apt-get install -y -q chromium || ($SUDO apt-get update -q && $SUDO apt-get install -y -q chromium)) >/dev/null
fi
if [ ! -d node_modules/playwright-core ]; then
  echo "== installing playwright-core (npm ci)"
  npm ci --no-audit --no-fund --loglevel=error >/dev/null
fi
