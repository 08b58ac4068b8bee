#!/usr/bin/env bash
# Builds the operator page into a folder mapserver serves with --web-root (default web/dist):
# installs the pinned npm packages (npm ci, from package-lock.json) unless present, then copies
# the page and Leaflet's dist files (no CDN: the page works without internet).
#   web/build.sh [OUT_DIR]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="${1:-$here/dist}"
cd "$here"
if [[ ! -f node_modules/leaflet/dist/leaflet.js || ! -d node_modules/playwright-core ]]; then
  npm ci --no-audit --no-fund
fi
rm -rf "$out"
mkdir -p "$out/vendor/images"
cp src/index.html src/app.js src/app.css "$out/"
cp node_modules/leaflet/dist/leaflet.js node_modules/leaflet/dist/leaflet.css "$out/vendor/"
cp node_modules/leaflet/dist/images/*.png "$out/vendor/images/"
echo "web page built in $out"
