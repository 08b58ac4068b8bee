#!/usr/bin/env bash
# Installs the Debian 12 packages the project builds, tests and runs with.
# Needs root (or sudo). Safe to run again.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libceres-dev libcgal-dev libsqlite3-dev sqlite3
  libcpp-httplib-dev libprotobuf-dev protobuf-compiler
  libproj-dev proj-bin
  libgtest-dev libgmock-dev libbenchmark-dev
  gdal-bin python3 python3-numpy python3-scipy python3-sklearn
  wrk nginx-light curl
  chromium
  librsvg2-bin
)
export DEBIAN_FRONTEND=noninteractive
echo "[install-deps] apt-get update"
$SUDO apt-get update -qq
echo "[install-deps] apt-get install ${#PACKAGES[@]} packages"
$SUDO apt-get install -y -qq --no-install-recommends "${PACKAGES[@]}" >/dev/null
echo "[install-deps] done"
