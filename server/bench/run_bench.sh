#!/usr/bin/env bash
# Tile GET throughput and latency of mapserver, side by side with nginx serving the same tiles
# as pre-written static files, both measured by wrk on loopback in one run.
#
#   server/bench/run_bench.sh [--build DIR] [--db MAP.sqlite | --geojson FILE]
#                             [--duration 10s] [--connections 8] [--wrk-threads 2]
#                             [--server-threads 16]
#
# Without --db, imports --geojson (default: the Hamburg 2 km2 OSM extract) with `mapctl import`
# into a temporary map. Prints a Markdown table (requests/s, p50, p99, errors) per server.
# Everything lives in a temporary folder that is removed at the end; both servers are stopped.
set -euo pipefail

ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
BUILD="$ROOT/build"
DB=""
GEOJSON="$ROOT/../shared/data/osm_hamburg/hamburg_city_2km2.geojson"
DURATION="10s"
CONNECTIONS=8
WRK_THREADS=2
SERVER_THREADS=16
while [ $# -gt 0 ]; do
  case "$1" in
    --build) BUILD="$2"; shift 2 ;;
    --db) DB="$2"; shift 2 ;;
    --geojson) GEOJSON="$2"; shift 2 ;;
    --duration) DURATION="$2"; shift 2 ;;
    --connections) CONNECTIONS="$2"; shift 2 ;;
    --wrk-threads) WRK_THREADS="$2"; shift 2 ;;
    --server-threads) SERVER_THREADS="$2"; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) echo "run_bench.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
for tool in wrk nginx curl jq; do
  command -v "$tool" >/dev/null || { echo "run_bench.sh: '$tool' is not installed" >&2; exit 1; }
done
[ -x "$BUILD/bin/mapserver" ] || { echo "run_bench.sh: no $BUILD/bin/mapserver (build it)" >&2; exit 1; }
if [ "$CONNECTIONS" -gt "$SERVER_THREADS" ]; then
  echo "run_bench.sh: --connections $CONNECTIONS > --server-threads $SERVER_THREADS: mapserver" \
       "holds one worker per keep-alive connection, the rest would queue" >&2
fi

WORK="$(mktemp -d /tmp/rl_bench_XXXXXX)"
chmod 755 "$WORK"   # nginx workers run as another user when started by root.
MAPSERVER_PID=""
cleanup() {
  if [ -n "$MAPSERVER_PID" ]; then kill -TERM "$MAPSERVER_PID" 2>/dev/null || true; wait "$MAPSERVER_PID" 2>/dev/null || true; fi
  if [ -f "$WORK/nginx/nginx.pid" ]; then kill -TERM "$(cat "$WORK/nginx/nginx.pid")" 2>/dev/null || true; fi
  sleep 0.2
  rm -rf "$WORK"
}
trap cleanup EXIT

free_port() {
  /usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'
}

# 1. The map.
if [ -z "$DB" ]; then
  [ -x "$BUILD/bin/mapctl" ] || { echo "run_bench.sh: no $BUILD/bin/mapctl to import $GEOJSON" >&2; exit 1; }
  DB="$WORK/map.sqlite"
  echo "# importing $(basename "$GEOJSON")" >&2
  "$BUILD/bin/mapctl" import --db "$DB" "$GEOJSON" > "$WORK/import.log" 2>&1 \
    || { cat "$WORK/import.log" >&2; exit 1; }
fi

# 2. mapserver on a free port (it logs the port it bound).
"$BUILD/bin/mapserver" --db "$DB" --listen 127.0.0.1:0 --threads "$SERVER_THREADS" \
  2> "$WORK/mapserver.log" &
MAPSERVER_PID=$!
MS_PORT=""
for _ in $(seq 1 200); do
  MS_PORT="$(sed -n 's/.*listening on 127\.0\.0\.1:\([0-9]*\).*/\1/p' "$WORK/mapserver.log" | head -1)"
  [ -n "$MS_PORT" ] && break
  sleep 0.05
done
[ -n "$MS_PORT" ] || { cat "$WORK/mapserver.log" >&2; exit 1; }
MS="http://127.0.0.1:$MS_PORT"

# 3. Every tile of the map, fetched once from mapserver and written as static files for nginx.
BOUNDS="$(curl -sf "$MS/api/v1/map?format=json" | jq -r '.bounds | "\(.minLonDeg),\(.minLatDeg),\(.maxLonDeg),\(.maxLatDeg)"')"
curl -sf "$MS/api/v1/tiles?bbox=$BOUNDS&format=json" | jq -r '.tiles[].id' > "$WORK/tile_ids.txt"
NUM_TILES="$(wc -l < "$WORK/tile_ids.txt")"
[ "$NUM_TILES" -gt 0 ] || { echo "run_bench.sh: the map has no tiles" >&2; exit 1; }
mkdir -p "$WORK/static/api/v1/tiles"
TOTAL_BYTES=0
while read -r id; do
  curl -sf -o "$WORK/static/api/v1/tiles/$id" "$MS/api/v1/tiles/$id"
  TOTAL_BYTES=$((TOTAL_BYTES + $(stat -c %s "$WORK/static/api/v1/tiles/$id")))
done < "$WORK/tile_ids.txt"
chmod -R a+rX "$WORK/static"
echo "# $NUM_TILES tiles, $((TOTAL_BYTES / NUM_TILES)) bytes per tile on average" >&2

# 4. nginx with its own config, pid and temp paths, on loopback.
NG_PORT="$(free_port)"
mkdir -p "$WORK/nginx"
WORKERS="$(nproc)"
sed -e "s#@WORK@#$WORK#g" -e "s#@ROOT@#$WORK/static#g" -e "s#@PORT@#$NG_PORT#g" \
    -e "s#@WORKERS@#$WORKERS#g" "$ROOT/server/bench/nginx-bench.conf.in" > "$WORK/nginx/nginx.conf"
nginx -p "$WORK/nginx" -c "$WORK/nginx/nginx.conf" 2> "$WORK/nginx/start.log" \
  || { cat "$WORK/nginx/start.log" >&2; exit 1; }
NG="http://127.0.0.1:$NG_PORT"
for _ in $(seq 1 100); do curl -sf -o /dev/null "$NG/api/v1/tiles/$(head -1 "$WORK/tile_ids.txt")" && break; sleep 0.05; done
# Same bytes from both.
FIRST="$(head -1 "$WORK/tile_ids.txt")"
cmp <(curl -sf "$MS/api/v1/tiles/$FIRST") <(curl -sf "$NG/api/v1/tiles/$FIRST") \
  || { echo "run_bench.sh: nginx and mapserver disagree on tile $FIRST" >&2; exit 1; }

# 5. wrk against each, same script, same settings. A short warm-up first.
export TILE_IDS="$WORK/tile_ids.txt"
run_wrk() {  # name url
  wrk -t "$WRK_THREADS" -c "$CONNECTIONS" -d 2s -s "$ROOT/server/bench/tiles.lua" "$2" > /dev/null
  wrk -t "$WRK_THREADS" -c "$CONNECTIONS" -d "$DURATION" --latency -s "$ROOT/server/bench/tiles.lua" \
    "$2" > "$WORK/wrk_$1.txt"
}
run_wrk nginx "$NG"
run_wrk mapserver "$MS"

# wrk prints latencies as 123.45us / 1.23ms / 1.23s; report milliseconds.
to_ms() {
  awk -v v="$1" 'BEGIN { n = v + 0; if (v ~ /us$/) n /= 1000; else if (v ~ /ms$/) n = n;
                         else if (v ~ /s$/) n *= 1000; printf "%.3f", n }'
}
row() {  # name
  local f="$WORK/wrk_$1.txt"
  local rps p50 p99 errs
  rps="$(awk '/^Requests\/sec:/ { print $2 }' "$f")"
  p50="$(to_ms "$(awk '$1 == "50%" { print $2 }' "$f")")"
  p99="$(to_ms "$(awk '$1 == "99%" { print $2 }' "$f")")"
  errs="$(sed -n 's/^non2xx_or_errors=//p' "$f")"
  printf '| %s | %s | %s | %s | %s |\n' "$1" "$rps" "$p50" "$p99" "${errs:-?}"
  eval "RPS_$1=$rps; P99_$1=$p99"
}
echo
echo "Tile GET on loopback: $NUM_TILES tiles (mean $((TOTAL_BYTES / NUM_TILES)) B), wrk -t$WRK_THREADS -c$CONNECTIONS -d$DURATION, mapserver --threads $SERVER_THREADS, nginx $WORKERS workers; $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p')"
echo
echo "| server | requests/s | p50 ms | p99 ms | errors |"
echo "|---|---|---|---|---|"
row nginx
row mapserver
RATIO="$(awk -v a="$RPS_mapserver" -v b="$RPS_nginx" 'BEGIN { printf "%.2f", a / b }')"
echo
echo "mapserver/nginx throughput: $RATIO (target >= 0.5); mapserver p99 $P99_mapserver ms (target < 5)"
