#!/usr/bin/env bash
# The fleet experiment on simulated drives (issue 7): N drives with different routes and seeds
# through ONE simulated world (drivesim --world-seed) start from its prior map with errors
# (missing, removed and moved landmarks, position noise), localize against a real mapserver on
# loopback with real localizer processes and push their observations; after each drive one merge
# pass runs and an operator (this script) approves everything the review queue proposes; at the
# end the exported map is compared with the simulator's true world (fleet_compare.py) and the
# table is printed.
#
# usage: deploy/experiments/fleet.sh [--bin DIR] [--work DIR] [--drives N] [--duration S]
#                                    [--world-seed N] [--seeds LIST] [--sensors LIST]
#                                    [--map-errors MISSING,GONE,MOVED] [--route-area-m R]
#                                    [--route-center EAST,NORTH]
#   --bin         folder of drivesim, mapctl, mapserver, localizer (default: build/bin)
#   --work        output folder (default: a new temporary folder); table.md, summary.json there
#   --drives      number of drives (default: as many as --seeds)
#   --duration    seconds per drive (default 180)
#   --world-seed  the world and its prior map (default 5)
#   --seeds       comma-separated drivesim seeds, one per drive: route, traffic, noise (default
#                 34,67,83,101,113; without --route-area-m these are routes of world 5 that start
#                 within 12 m of one junction, found by scanning seeds 1-120). With --drives N > the
#                 list, drive k > the list uses seed 1000 + k.
#   --route-area-m  the drives stay within this radius (m) of --route-center (drivesim
#                 --route-area-m; default 300): a fleet that serves one district drives its streets
#                 again and again, so each changed landmark there is seen by several drives (five
#                 180 s random walks through the 300 m disc of world 5 see 6 of its gone landmarks,
#                 64 missing and 15 moved ones from 3, 3 and 2 drives or more; without the area,
#                 from one junction: 2, 13 and 18). 0: the whole network (the first design).
#   --route-center  EAST,NORTH (m, the world frame) of the area (default: the middle of the roads)
#   --sensors     localizer sensors (default radar,lidar,wheel,imu,gnss; radar-only vehicles
#                 send their candidates with a kind, not a class, so their additions need the map
#                 or a classified drive: mapdb/MERGE.md, "Candidates of unknown class")
#   --map-errors  shares of the prior map's errors (drivesim --map-missing, --map-gone,
#                 --map-moved; default 0.1,0.1,0.1, five times drivesim's defaults, so that a few
#                 drives meet enough of each kind to count; position noise 0.15 m per axis)
# The drives run one after the other, minutes apart (the localizer stamps a simulated drive with
# the wall clock), so the merge runs with --min-unseen-span-s 0: the persistence model's demand
# that the misses spread over an hour (mapdb/MERGE.md) stands for drives on different days, which
# these are meant to be; the other conditions (P(exists) < 0.05, 2 distinct drives) stay.
# Exit status: 0 when the experiment ran (whatever the figures), else 1 with the reason.
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
bin="$root/build/bin"
work=""
drives=
duration=180
world_seed=5
seeds=34,67,83,101,113
sensors="radar,lidar,wheel,imu,gnss"
map_errors=0.1,0.1,0.1
route_area_m=300
route_center=""
py=/usr/bin/python3
while [[ $# -gt 0 ]]; do
  case "$1" in
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    --bin) bin="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --drives) drives="$2"; shift 2 ;;
    --duration) duration="$2"; shift 2 ;;
    --world-seed) world_seed="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --sensors) sensors="$2"; shift 2 ;;
    --map-errors) map_errors="$2"; shift 2 ;;
    --route-area-m) route_area_m="$2"; shift 2 ;;
    --route-center) route_center="$2"; shift 2 ;;
    *) echo "fleet: unknown argument '$1'" >&2; exit 1 ;;
  esac
done
fail() { echo "fleet: $*" >&2; exit 1; }
for b in drivesim mapctl mapserver localizer; do [[ -x "$bin/$b" ]] || fail "no $bin/$b (build it first)"; done
[[ "$seeds" =~ ^[0-9]+(,[0-9]+)*$ ]] || fail "--seeds must be comma-separated non-negative integers"
IFS=, read -r -a seed_list <<< "$seeds"
[[ -n "$drives" ]] || drives="${#seed_list[@]}"
[[ "$drives" =~ ^[1-9][0-9]*$ ]] || fail "--drives must be a positive integer"
IFS=, read -r map_missing map_gone map_moved <<< "$map_errors"
[[ -n "$map_moved" ]] || fail "--map-errors needs three shares: MISSING,GONE,MOVED"
[[ "$world_seed" =~ ^[0-9]+$ ]] || fail "--world-seed must be a non-negative integer"
[[ "$route_area_m" =~ ^[0-9]+([.][0-9]+)?$ ]] || fail "--route-area-m must be a non-negative number of metres"
[[ -z "$route_center" || "$route_center" =~ ^-?[0-9]+([.][0-9]+)?,-?[0-9]+([.][0-9]+)?$ ]] \
  || fail "--route-center must be EAST,NORTH in metres"
route_args=(--route-area-m "$route_area_m")
[[ -z "$route_center" ]] || route_args+=(--route-center "$route_center")
[[ "$duration" =~ ^[0-9]+([.][0-9]+)?$ ]] || fail "--duration must be a positive number of seconds"
command -v curl >/dev/null || fail "curl is needed"
[[ -x "$py" ]] || fail "$py (with numpy and scipy) is needed"
[[ -n "$work" ]] || work="$(mktemp -d /tmp/fleet.XXXXXX)"
mkdir -p "$work"
work="$(cd "$work" && pwd)"
db="$work/map.sqlite"
rm -f "$db" "$db-wal" "$db-shm"

# 1. The drives: one world, one prior map, a route and noise per seed.
drive_dirs=()
used_seeds=()
for k in $(seq "$drives"); do
  d="$work/drive$k"
  s="${seed_list[$((k - 1))]:-$((1000 + k))}"
  used_seeds+=("$s")
  "$bin/drivesim" --scenario city --vehicle car --seed "$s" --world-seed "$world_seed" \
    --map-missing "$map_missing" --map-gone "$map_gone" --map-moved "$map_moved" --duration "$duration" "${route_args[@]}" --out "$d" --quiet || fail "drivesim drive $k failed"
  drive_dirs+=("$d")
done
for k in $(seq 2 "$drives"); do
  cmp -s "$work/drive1/map.geojson" "$work/drive$k/map.geojson" || fail "drive $k has another prior map"
done

# 2. The prior map in a fresh SQLite file, served on a free loopback port; merging only when this
#    script runs `mapctl merge` (--merge-interval-s 0).
#    Two steps: the first feature alone into the empty store, then the whole map through the
#    ordinary write path. The bulk load into an empty store (schema 5) wrote wrong covariances
#    when this was written (BindLandmark in mapdb/sqlite_map_store_write.cc indexes
#    covariance_en_m2 by the row's offset in a multi-row INSERT); the check below catches any
#    import whose covariances differ from the prior map's sigma.
"$py" -c '
import json, sys
d = json.load(open(sys.argv[1])); d["features"] = d["features"][:1]; json.dump(d, open(sys.argv[2], "w"))' \
  "$work/drive1/map.geojson" "$work/first_feature.geojson"
"$bin/mapctl" import --quiet --db "$db" "$work/first_feature.geojson" > "$work/import.txt"
"$bin/mapctl" import --quiet --db "$db" "$work/drive1/map.geojson" >> "$work/import.txt"
"$bin/mapctl" export --db "$db" --out "$work/imported.geojson" > /dev/null
"$py" -c '
import json, sys
prior = {f["properties"]["id"]: f["properties"]["sigma"] for f in json.load(open(sys.argv[1]))["features"]}
bad = [f["properties"]["id"] for f in json.load(open(sys.argv[2]))["features"]
       if abs(f["properties"].get("sigma", -1) - prior.get(f["properties"]["id"], -2)) > 1e-3]
if len(prior) != sum(1 for _ in json.load(open(sys.argv[2]))["features"]) or bad:
    sys.exit(f"fleet: the imported map differs from the prior: {len(bad)} landmarks with another sigma, e.g. {bad[:3]}")
' "$work/drive1/map.geojson" "$work/imported.geojson" || fail "mapctl import wrote a wrong map"
source "$here/mapserver_lib.sh"
start_mapserver fleet "$db" "$work"

# 3. Drive, merge, approve: each drive localizes against the map the drives before it made.
: > "$work/approvals.txt"
for k in $(seq "$drives"); do
  out="$work/run$k"
  rm -rf "$out"
  "$bin/localizer" run --quiet --drive "$work/drive$k" --out "$out" --map "$url" --push \
    --sensors "$sensors" --vehicle-id "car$k" --drive-id "fleet-world$world_seed-drive$k" \
    --token "$vehicle_token" > "$out.log" 2>&1 \
    || fail "localizer drive $k failed: $(tail -3 "$out.log")"
  "$bin/mapctl" merge --db "$db" --min-unseen-span-s 0 > "$work/merge$k.txt" 2>&1 \
    || fail "mapctl merge failed: $(tail -3 "$work/merge$k.txt")"
  curl -sf "${auth[@]}" "$url/api/v1/changes?status=pending&format=json" > "$work/pending$k.json"
  for id in $("$py" -c '
import json, sys
for c in json.load(open(sys.argv[1])).get("changes", []): print(c["id"])' "$work/pending$k.json"); do
    if curl -sf -X POST "${auth[@]}" "$url/api/v1/changes/$id/approve?comment=fleet-experiment&format=json" \
      > /dev/null; then
      echo "drive $k: approved $id" >> "$work/approvals.txt"
    else
      # 409: the landmark changed since the proposal (another approved change); the next pass
      # proposes again from the evidence.
      echo "drive $k: approving $id refused" >> "$work/approvals.txt"
    fi
  done
done

# 4. Export and compare with the true world.
curl -sf "${auth[@]}" "$url/api/v1/changes?status=all&format=json" > "$work/changes.json"
"$bin/mapctl" export --db "$db" --include-inactive --out "$work/merged.geojson" > /dev/null
"$py" "$here/fleet_compare.py" --world "$work/drive1/world.geojson" --prior "$work/drive1/map.geojson" \
  --merged "$work/merged.geojson" --changes "$work/changes.json" --summary-out "$work/summary.json" \
  --drives "${drive_dirs[@]}" --min-drives-retire 2 \
  --title "$drives drives of $duration s, world seed $world_seed, seeds $(IFS=,; echo "${used_seeds[*]}"), sensors $sensors, map errors $map_errors, route area $route_area_m m${route_center:+ around $route_center}" \
  | tee "$work/table.md"
echo "work folder: $work"
