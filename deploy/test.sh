#!/usr/bin/env bash
# Sets up and runs the whole test suite: packages, configure (warnings as errors), build, ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${RL_SKIP_DEPS:-0}" != "1" ]; then bash deploy/install-deps.sh; fi
# The operator page's npm packages (Leaflet; playwright-core for the chromium end-to-end test),
# pinned by web/package-lock.json.
if ! command -v npm >/dev/null; then apt-get install -y nodejs npm; fi
(cd web && npm ci --no-audit --no-fund)
JOBS="${RL_JOBS:-$(nproc)}"
cmake --preset ci -G Ninja
cmake --build --preset ci -j "$JOBS"
ctest --preset ci -j "$JOBS"
