#!/usr/bin/env bash
# Sets up and runs the whole test suite: packages, configure (warnings as errors), build, ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${RL_SKIP_DEPS:-0}" != "1" ]; then bash deploy/install-deps.sh; fi
JOBS="${RL_JOBS:-$(nproc)}"
cmake --preset ci -G Ninja
cmake --build --preset ci -j "$JOBS"
ctest --preset ci -j "$JOBS"
