#!/usr/bin/env bash
# Memory of mapserver serving a large map: resident set size (VmRSS) and its peak (VmHWM) after
# serving random tiles of the whole map with wrk on loopback.
#
#   server/bench/rss_bench.sh --db MAP.sqlite [--build DIR] [--tiles 20000] [--duration 30s]
#                             [--connections 16] [--server-threads 16]
#
# MAP.sqlite: e.g. the 1e7-landmark map of `mapctl bench-scale --sizes 1e7 --keep --dir D`
# (D/bench_10000000.sqlite). --tiles random tile ids of the map (from its `tiles` table, with
# the sqlite3 tool) are cycled by server/bench/tiles.lua; every connection holds one server
# thread, so --connections = --server-threads opens every read connection of the store.
# Prints one table row: RSS after start, after the run, peak, requests/s, p99, errors.
set -euo pipefail

ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
BUILD="$ROOT/build"
DB=""
TILES=20000
DURATION="30s"
CONNECTIONS=16
SERVER_THREADS=16
while [ $# -gt 0 ]; do
  case "$1" in
    --build) BUILD="$2"; shift 2 ;;
    --db) DB="$2"; shift 2 ;;
    --tiles) TILES="$2"; shift 2 ;;
    --duration) DURATION="$2"; shift 2 ;;
    --connections) CONNECTIONS="$2"; shift 2 ;;
    --server-threads) SERVER_THREADS="$2"; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) echo "rss_bench.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[ -n "$DB" ] || { echo "rss_bench.sh: --db MAP.sqlite is required" >&2; exit 2; }
[ -f "$DB" ] || { echo "rss_bench.sh: no map file '$DB'" >&2; exit 1; }
for tool in wrk sqlite3; do
  command -v "$tool" >/dev/null || { echo "rss_bench.sh: '$tool' is not installed" >&2; exit 1; }
done
[ -x "$BUILD/bin/mapserver" ] || { echo "rss_bench.sh: no $BUILD/bin/mapserver (build it)" >&2; exit 1; }

WORK="$(mktemp -d /tmp/rl_rss_XXXXXX)"
PID=""
cleanup() {
  if [ -n "$PID" ]; then kill -TERM "$PID" 2>/dev/null || true; wait "$PID" 2>/dev/null || true; fi
  rm -rf "$WORK"
}
trap cleanup EXIT

sqlite3 -readonly "$DB" "SELECT id FROM tiles ORDER BY random() LIMIT $TILES" > "$WORK/tile_ids.txt"
[ -s "$WORK/tile_ids.txt" ] || { echo "rss_bench.sh: the map has no tiles" >&2; exit 1; }

"$BUILD/bin/mapserver" --db "$DB" --listen 127.0.0.1:0 --threads "$SERVER_THREADS" \
  2> "$WORK/mapserver.log" &
PID=$!
PORT=""
for _ in $(seq 1 400); do
  PORT="$(sed -n 's/.*listening on 127\.0\.0\.1:\([0-9]*\).*/\1/p' "$WORK/mapserver.log" | head -1)"
  [ -n "$PORT" ] && break
  sleep 0.05
done
[ -n "$PORT" ] || { cat "$WORK/mapserver.log" >&2; exit 1; }
kib() { awk -v k="$1" '$1 == k":" { print $2 }' "/proc/$PID/status"; }
RSS_START="$(kib VmRSS)"

export TILE_IDS="$WORK/tile_ids.txt"
wrk -t 2 -c "$CONNECTIONS" -d "$DURATION" --latency -s "$ROOT/server/bench/tiles.lua" \
  "http://127.0.0.1:$PORT" > "$WORK/wrk.txt"
RSS_END="$(kib VmRSS)"
PEAK="$(kib VmHWM)"
RPS="$(awk '/^Requests\/sec:/ { print $2 }' "$WORK/wrk.txt")"
P99="$(awk '$1 == "99%" { print $2 }' "$WORK/wrk.txt")"
ERRS="$(sed -n 's/^non2xx_or_errors=//p' "$WORK/wrk.txt")"
MAP_MB="$(( $(stat -c %s "$DB") / 1000000 ))"
echo "| map | map MB | tiles cycled | connections | RSS start MiB | RSS end MiB | peak RSS MiB | requests/s | p99 | errors |"
echo "|---|---|---|---|---|---|---|---|---|---|"
printf '| %s | %s | %s | %s | %.0f | %.0f | %.0f | %s | %s | %s |\n' "$(basename "$DB")" "$MAP_MB" \
  "$(wc -l < "$WORK/tile_ids.txt")" "$CONNECTIONS" "$(echo "$RSS_START / 1024" | bc -l)" \
  "$(echo "$RSS_END / 1024" | bc -l)" "$(echo "$PEAK / 1024" | bc -l)" "$RPS" "$P99" "${ERRS:-?}"
