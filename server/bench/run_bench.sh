#!/usr/bin/env bash
# Tile GET throughput and latency of mapserver, side by side with nginx serving the same tiles
# as pre-written static files, both measured by wrk on loopback in one run.
#
#   server/bench/run_bench.sh [--build DIR] [--db MAP.sqlite | --geojson FILE]
#                             [--duration 10s] [--connections 8] [--wrk-threads 2]
#                             [--server-threads 16] [--nginx-workers N] [--rounds 3]
#
# Without --db, imports --geojson (default: the Hamburg 2 km2 OSM extract) with `mapctl import`
# into a temporary map. The two servers are measured alternately for --rounds rounds (so a
# change in the machine's load hits both) and the table gives each round and the median
# (requests/s, p50, p99, errors).
# nginx gets as many worker processes as there are connections (--nginx-workers), so that both
# servers have the same number of busy threads: on a machine that others load too, the kernel
# shares CPU time per runnable thread, and 2 nginx workers against 8 busy mapserver threads
# would measure the scheduler, not the servers. On an idle machine the worker count hardly
# matters for nginx.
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
ROUNDS=3
NGINX_WORKERS=""
while [ $# -gt 0 ]; do
  case "$1" in
    --build) BUILD="$2"; shift 2 ;;
    --db) DB="$2"; shift 2 ;;
    --geojson) GEOJSON="$2"; shift 2 ;;
    --duration) DURATION="$2"; shift 2 ;;
    --connections) CONNECTIONS="$2"; shift 2 ;;
    --wrk-threads) WRK_THREADS="$2"; shift 2 ;;
    --server-threads) SERVER_THREADS="$2"; shift 2 ;;
    --rounds) ROUNDS="$2"; shift 2 ;;
    --nginx-workers) NGINX_WORKERS="$2"; shift 2 ;;
    -h|--help) sed -n '2,19p' "$0"; exit 0 ;;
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
WORKERS="${NGINX_WORKERS:-$CONNECTIONS}"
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

# 5. wrk against each, same script, same settings, alternating; a short warm-up first.
export TILE_IDS="$WORK/tile_ids.txt"
run_wrk() {  # name url round
  wrk -t "$WRK_THREADS" -c "$CONNECTIONS" -d 2s -s "$ROOT/server/bench/tiles.lua" "$2" > /dev/null
  wrk -t "$WRK_THREADS" -c "$CONNECTIONS" -d "$DURATION" --latency -s "$ROOT/server/bench/tiles.lua" \
    "$2" > "$WORK/wrk_$1_$3.txt"
}
LOAD_BEFORE="$(cut -d' ' -f1 /proc/loadavg)"
for round in $(seq 1 "$ROUNDS"); do
  run_wrk nginx "$NG" "$round"
  run_wrk mapserver "$MS" "$round"
done
LOAD_AFTER="$(cut -d' ' -f1 /proc/loadavg)"

# wrk prints latencies as 123.45us / 1.23ms / 1.23s; report milliseconds.
to_ms() {
  awk -v v="$1" 'BEGIN { n = v + 0; if (v ~ /us$/) n /= 1000; else if (v ~ /ms$/) n = n;
                         else if (v ~ /s$/) n *= 1000; printf "%.3f", n }'
}
# One line "rps p50_ms p99_ms errors" per round file.
measure() {  # file
  local rps p50 p99 errs
  rps="$(awk '/^Requests\/sec:/ { print $2 }' "$1")"
  p50="$(to_ms "$(awk '$1 == "50%" { print $2 }' "$1")")"
  p99="$(to_ms "$(awk '$1 == "99%" { print $2 }' "$1")")"
  errs="$(sed -n 's/^non2xx_or_errors=//p' "$1")"
  echo "$rps $p50 $p99 ${errs:-?}"
}
median() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }

echo
echo "Tile GET on loopback: $NUM_TILES tiles (mean $((TOTAL_BYTES / NUM_TILES)) B), wrk -t$WRK_THREADS -c$CONNECTIONS -d$DURATION x $ROUNDS rounds, mapserver --threads $SERVER_THREADS, nginx $WORKERS workers; $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'); load average $LOAD_BEFORE before, $LOAD_AFTER after"
echo
echo "| server | round | requests/s | p50 ms | p99 ms | errors |"
echo "|---|---|---|---|---|---|"
for name in nginx mapserver; do
  : > "$WORK/$name.rows"
  for round in $(seq 1 "$ROUNDS"); do
    read -r rps p50 p99 errs <<< "$(measure "$WORK/wrk_${name}_$round.txt")"
    echo "$rps $p50 $p99 $errs" >> "$WORK/$name.rows"
    printf '| %s | %s | %s | %s | %s | %s |\n' "$name" "$round" "$rps" "$p50" "$p99" "$errs"
  done
done
for name in nginx mapserver; do
  rps="$(cut -d' ' -f1 "$WORK/$name.rows" | median)"
  p50="$(cut -d' ' -f2 "$WORK/$name.rows" | median)"
  p99="$(cut -d' ' -f3 "$WORK/$name.rows" | median)"
  printf '| **%s** | median | **%s** | **%s** | **%s** | |\n' "$name" "$rps" "$p50" "$p99"
  eval "RPS_$name=$rps; P99_$name=$p99"
done
# mapserver's own view: time from routing to response (no socket, no scheduling of wrk).
SERVER_P99="$(curl -sf "$MS/metrics" \
  | grep -F 'mapserver_http_request_duration_seconds_bucket{route="/api/v1/tiles/{id}",status="200"' \
  | sed 's/.*le="\([^"]*\)"} \(.*\)/\1 \2/' \
  | awk '{ le[NR] = $1; n[NR] = $2 } END { for (i = 1; i <= NR; ++i) if (n[i] >= 0.99 * n[NR]) { print le[i]; exit } }')"
echo
echo "mapserver in-process p99 (routing to response, from /metrics): <= ${SERVER_P99} s"
RATIO="$(awk -v a="$RPS_mapserver" -v b="$RPS_nginx" 'BEGIN { printf "%.2f", a / b }')"
echo
echo "mapserver/nginx throughput (medians): $RATIO (target >= 0.5); mapserver p99 $P99_mapserver ms (target < 5)"
