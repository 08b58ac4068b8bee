#!/usr/bin/env bash
# The main job on the embedded defaults: install packages, build, simulate a city drive with
# the bundled Hamburg world, import the drive's prior map into SQLite, serve it with mapserver
# on loopback, localize the drive against the server over HTTP (map tiles around the vehicle,
# observation batches pushed back with a vehicle token), print the accuracy table, and leave the
# server up with its operator page and the drive's report.
set -euo pipefail
cd "$(dirname "$0")/.."

OUT="demo-out"
PORT=8080
DURATION=120
SEED=7
SENSORS="radar,lidar,camera,wheel,imu,gnss"
INSTALL=1
BUILD=1
WAIT=1

usage() {
  cat <<USAGE
Usage: bash deploy/demo.sh [--out DIR] [--port N] [--duration S] [--seed N]
                           [--sensors LIST] [--no-deps] [--no-build] [--no-wait]

  --out DIR        where the drive, map, run and report go (default: $OUT)
  --port N         loopback port of the map server (default: $PORT)
  --duration S     simulated drive length in seconds (default: $DURATION)
  --seed N         simulator seed (default: $SEED)
  --sensors LIST   localizer sensors, e.g. radar or radar,camera,lidar,wheel,imu,gnss
                   (default: $SENSORS)
  --no-deps        do not install Debian packages
  --no-build       use the binaries already in build/bin
  --no-wait        stop the map server at the end instead of keeping it up
USAGE
}

while [ $# -gt 0 ]; do
  case "$1" in
    --out) OUT="$2"; shift 2 ;;
    --port) PORT="$2"; shift 2 ;;
    --duration) DURATION="$2"; shift 2 ;;
    --seed) SEED="$2"; shift 2 ;;
    --sensors) SENSORS="$2"; shift 2 ;;
    --no-deps) INSTALL=0; shift ;;
    --no-build) BUILD=0; shift ;;
    --no-wait) WAIT=0; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "demo: unknown option '$1'" >&2; usage >&2; exit 2 ;;
  esac
done

step() { echo; echo "== $*"; }

if [ "$INSTALL" = 1 ]; then step "Installing Debian packages"; bash deploy/install-deps.sh; fi
if [ "$BUILD" = 1 ]; then
  step "Building (cmake --preset default)"
  cmake --preset default -G Ninja >/dev/null
  cmake --build --preset default -j "$(nproc)"
fi
BIN="$PWD/build/bin"
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"

step "Simulating a ${DURATION} s city drive (car, 6 radars, seed $SEED) -> $OUT/drive"
"$BIN/drivesim" --scenario city --vehicle car --seed "$SEED" --duration "$DURATION" --out "$OUT/drive"

step "Importing the drive's prior map into SQLite -> $OUT/map.sqlite"
rm -f "$OUT/map.sqlite" "$OUT/map.sqlite-wal" "$OUT/map.sqlite-shm"
"$BIN/mapctl" import --db "$OUT/map.sqlite" "$OUT/drive/map.geojson"
"$BIN/mapctl" stats --db "$OUT/map.sqlite"

step "Building the operator web page (web/build.sh: Leaflet from npm, no CDN)"
bash web/build.sh "$OUT/web"
OPERATOR_TOKEN="operator-$(od -An -N8 -tx8 /dev/urandom | tr -d ' ')"
VEHICLE_TOKEN="vehicle-$(od -An -N8 -tx8 /dev/urandom | tr -d ' ')"
printf '%s operator demo-operator\n%s vehicle demo-vehicle\n' "$OPERATOR_TOKEN" "$VEHICLE_TOKEN" >"$OUT/tokens.txt"
chmod 600 "$OUT/tokens.txt"

step "Starting mapserver on 127.0.0.1:$PORT"
SERVER_ARGS=(--db "$OUT/map.sqlite" --listen "127.0.0.1:$PORT" --log-level warning
             --tokens "$OUT/tokens.txt" --web-root "$OUT/web")
"$BIN/mapserver" "${SERVER_ARGS[@]}" >"$OUT/mapserver.log" 2>&1 &
SERVER_PID=$!
cleanup() { kill "$SERVER_PID" 2>/dev/null || true; }
trap cleanup EXIT
for _ in $(seq 1 50); do
  if curl -fsS "http://127.0.0.1:$PORT/healthz" >/dev/null 2>&1; then break; fi
  if ! kill -0 "$SERVER_PID" 2>/dev/null; then
    echo "demo: mapserver exited; its log:" >&2; cat "$OUT/mapserver.log" >&2; exit 1
  fi
  sleep 0.2
done
curl -fsS "http://127.0.0.1:$PORT/api/v1/map?format=json"; echo

MAP_URL="http://127.0.0.1:$PORT"
step "Localizing the drive against $MAP_URL (sensors: $SENSORS), pushing observations -> $OUT/run"
# A fresh run folder: its tile cache and upload queue start empty (a kept queue would be sent
# first, which is right for a vehicle but not for a demonstration).
rm -rf "$OUT/run"
RL_VEHICLE_TOKEN="$VEHICLE_TOKEN" "$BIN/localizer" run --drive "$OUT/drive" --out "$OUT/run" \
  --map "$MAP_URL" --vehicle-id demo-vehicle --sensors "$SENSORS" >"$OUT/run.json"

step "Accuracy against the simulator's truth -> $OUT/report"
"$BIN/localizer" eval --drive "$OUT/drive" --run "$OUT/run" --report "$OUT/report" | tee "$OUT/accuracy.txt"

step "What the server received and proposed (GET /api/v1/fleet/stats, after its next merge pass)"
# mapserver merges every --merge-interval-s (10 s): wait (at most 60 s) until it merged this drive.
STATS=""
for _ in $(seq 1 120); do
  STATS="$(curl -fsS "$MAP_URL/api/v1/fleet/stats?format=json")"
  if echo "$STATS" | /usr/bin/python3 -c '
import json, sys
d = json.load(sys.stdin)
get = lambda k, c: int(d.get(k, d.get(c, 0)))
sys.exit(0 if get("merged_batch_seq", "mergedBatchSeq") >= get("last_batch_seq", "lastBatchSeq") else 1)'; then
    break
  fi
  sleep 0.5
done
echo "$STATS"
# The drive's report beside the operator page (the static handler serves plain file names).
cp "$OUT/report/cdf.svg" "$OUT/web/report-cdf.svg"
cp "$OUT/report/path.svg" "$OUT/web/report-path.svg"
cp "$OUT/report/eval.json" "$OUT/web/report-eval.json"
cp "$OUT/run/run_summary.json" "$OUT/web/report-run-summary.json"
{
  echo '<!doctype html><html><head><meta charset="utf-8"><title>Drive report</title></head><body>'
  echo "<h1>Drive report: $(basename "$OUT")/drive, seed $SEED, ${DURATION} s, sensors $SENSORS</h1>"
  echo "<p>Localized against <a href=\"/\">the map server</a> over HTTP; observations pushed as demo-vehicle.</p>"
  echo '<pre>'; sed 's/&/\&amp;/g; s/</\&lt;/g' "$OUT/accuracy.txt"; echo '</pre>'
  echo '<p><a href="report-run-summary.json">run_summary.json</a> &middot; <a href="report-eval.json">eval.json</a></p>'
  echo '<img src="report-cdf.svg" alt="error CDF"><img src="report-path.svg" alt="error along the path">'
  echo '</body></html>'
} >"$OUT/web/report.html"

echo
echo "Report: $OUT/report (SVG plots, JSON figures), on the web: $MAP_URL/report.html"
echo "Operator page: $MAP_URL/   (operator token: $OPERATOR_TOKEN)"
echo "Map API: http://127.0.0.1:$PORT/api/v1/map?format=json, /api/v1/tiles?lat=..&lon=..&radius_m=.., /metrics"
if [ "$WAIT" = 1 ]; then
  echo "The map server stays up; press Ctrl-C to stop it."
  wait "$SERVER_PID"
fi
