#!/usr/bin/env bash
# Observation ingest while serving tiles: one mapserver with --tokens, two wrk processes on
# loopback at the same time (one POSTing ObservationBatches with fresh batch ids, one GETting
# tiles), then the stored record count is checked against what wrk sent.
#
#   server/bench/ingest_bench.sh [--build DIR] [--duration 10s] [--observations 500]
#                                [--ingest-connections 4] [--tile-connections 4]
#                                [--landmarks 20000] [--merge-interval-s 0]
#
# Prints one table row: batches/s, landmark observations/s, ingest p50/p99, tiles/s, tile p99.
# Everything lives in a temporary folder that is removed at the end.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
BUILD="$ROOT/build"
DURATION="10s"
OBSERVATIONS=500
INGEST_CONN=4
TILE_CONN=4
LANDMARKS=20000
MERGE_INTERVAL=0
while [ $# -gt 0 ]; do
  case "$1" in
    --build) BUILD="$2"; shift 2 ;;
    --duration) DURATION="$2"; shift 2 ;;
    --observations) OBSERVATIONS="$2"; shift 2 ;;
    --ingest-connections) INGEST_CONN="$2"; shift 2 ;;
    --tile-connections) TILE_CONN="$2"; shift 2 ;;
    --landmarks) LANDMARKS="$2"; shift 2 ;;
    --merge-interval-s) MERGE_INTERVAL="$2"; shift 2 ;;
    -h|--help) sed -n 2,12p "$0"; exit 0 ;;
    *) echo "ingest_bench.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
for tool in wrk "$BUILD/bin/mapserver" "$BUILD/bin/fleet_bench_fixture"; do
  command -v "$tool" >/dev/null || { echo "ingest_bench.sh: $tool not found (build mapserver and fleet_bench_fixture)" >&2; exit 1; }
done
WORK="$(mktemp -d)"
SERVER_PID=""
cleanup() { [ -n "$SERVER_PID" ] && kill "$SERVER_PID" 2>/dev/null; wait 2>/dev/null; rm -rf "$WORK"; }
trap cleanup EXIT
"$BUILD/bin/fleet_bench_fixture" "$WORK" "$LANDMARKS" "$OBSERVATIONS"
"$BUILD/bin/mapserver" --db "$WORK/map.sqlite" --tokens "$WORK/tokens.txt" --listen 127.0.0.1:0 \
  --log-level warning --uploads-per-s 1000000 --merge-interval-s "$MERGE_INTERVAL" \
  --max-batch-kib 8192 2> "$WORK/server.log" &
SERVER_PID=$!
# --log-level warning hides the port line: find the port from the socket table.
PORT=""
for _ in $(seq 100); do
  PORT="$(ss -ltnp 2>/dev/null | awk -v pid="pid=$SERVER_PID," '$0 ~ pid {split($4, a, ":"); print a[length(a)]}' | head -1)"
  [ -n "$PORT" ] && break
  sleep 0.1
done
[ -n "$PORT" ] || { echo "mapserver did not start:"; cat "$WORK/server.log"; exit 1; }
URL="http://127.0.0.1:$PORT"
export BATCH_REST="$WORK/batch_rest.bin" TOKEN="bench-vehicle-token-0123456789" RUN_ID="$$"
export TILE_IDS="$WORK/tile_ids.txt"
wrk -t1 -c"$INGEST_CONN" -d"$DURATION" --latency -s "$ROOT/server/bench/ingest.lua" "$URL" > "$WORK/ingest.txt" &
INGEST_PID=$!
wrk -t1 -c"$TILE_CONN" -d"$DURATION" --latency -s "$ROOT/server/bench/tiles.lua" "$URL" > "$WORK/tiles.txt" &
TILES_PID=$!
wait "$INGEST_PID" "$TILES_PID"
STORED="$(curl -s "$URL/api/v1/fleet/stats?format=json" | tr -d ' \n' | sed -n 's/.*"observations":"\{0,1\}\([0-9]*\).*/\1/p')"
rate() { awk '/Requests\/sec/ {print $2}' "$1"; }
pct() { awk -v p="$2" '$1 == p {print $2}' "$1"; }
errors() { awk -F= '/non2xx_or_errors/ {print $2}' "$1"; }
SENT="$(awk '/requests in/ {print $1}' "$WORK/ingest.txt")"
BATCHES_S="$(rate "$WORK/ingest.txt")"
OBS_S="$(awk -v b="$BATCHES_S" -v n="$OBSERVATIONS" 'BEGIN {printf "%.0f", b * n}')"
echo
echo "| observations/batch | ingest conns | batches/s | observations/s | ingest p50 | ingest p99 | ingest errors | tile conns | tiles/s | tile p99 | tile errors | stored / sent observations |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
echo "| $OBSERVATIONS | $INGEST_CONN | $BATCHES_S | $OBS_S | $(pct "$WORK/ingest.txt" 50%) | $(pct "$WORK/ingest.txt" 99%) | $(errors "$WORK/ingest.txt") | $TILE_CONN | $(rate "$WORK/tiles.txt") | $(pct "$WORK/tiles.txt" 99%) | $(errors "$WORK/tiles.txt") | $STORED / $((SENT * OBSERVATIONS)) |"
