#!/usr/bin/env bash
# The fleet experiment on real data (issue 7): the five MRCLAM robots localize against a copy of
# the 15-landmark map shifted by 0.3-0.5 m, served by a real mapserver on loopback, and push their
# observations; the merge proposes changes, an operator (this script) approves the refinements
# and moves through the review API, and the exported map is compared with the Vicon positions.
#
# usage: deploy/experiments/mrclam_merge.sh [--bin DIR] [--data DIR] [--work DIR] [--seed N]
#                                          [--min-m M] [--max-m M] [--sigma-m M] [--rounds N]
#   --bin    folder of mapctl, mapserver, localizer (default: build/bin)
#   --data   folder of the drives (default: ../shared/data/drives)
#   --work   output folder (default: a new temporary folder); summary.json, table.md there
#   --rounds push/merge/approve rounds (default 1); a round > 1 localizes against the map the
#            previous round merged
#   --min-m 0 --max-m 0: the map not shifted (the merge's noise floor, mapdb/MERGE.md)
# WORK/diagnosis.md: bias or noise (mrclam_diagnose.py over the records the merge fused).
# Exit status: 0 when the experiment ran (whatever the errors), else 1 with the reason.
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
bin="$root/build/bin"
data="$root/../shared/data/drives"
work=""
seed=7
min_m=0.3
max_m=0.5
sigma_m=0.4
rounds=1
py=/usr/bin/python3
while [[ $# -gt 0 ]]; do
  case "$1" in
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    --bin) bin="$2"; shift 2 ;;
    --data) data="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --min-m) min_m="$2"; shift 2 ;;
    --max-m) max_m="$2"; shift 2 ;;
    --sigma-m) sigma_m="$2"; shift 2 ;;
    --rounds) rounds="$2"; shift 2 ;;
    *) echo "mrclam_merge: unknown argument '$1'" >&2; exit 1 ;;
  esac
done
fail() { echo "mrclam_merge: $*" >&2; exit 1; }
for b in mapctl mapserver localizer; do [[ -x "$bin/$b" ]] || fail "no $bin/$b (build it first)"; done
for n in 1 2 3 4 5; do [[ -f "$data/mrclam1_robot$n/drive.json" ]] || fail "no $data/mrclam1_robot$n"; done
[[ "$rounds" =~ ^[1-9][0-9]*$ ]] || fail "--rounds must be a positive integer"
command -v curl >/dev/null || fail "curl is needed"
[[ -n "$work" ]] || work="$(mktemp -d /tmp/mrclam_merge.XXXXXX)"
mkdir -p "$work"
work="$(cd "$work" && pwd)"
truth="$data/mrclam1_robot1/map.geojson"
db="$work/map.sqlite"
rm -f "$db" "$db-wal" "$db-shm"

# 1. The shifted prior map in a fresh SQLite file.
"$py" "$here/mrclam_shift_map.py" --map "$truth" --out "$work/shifted.geojson" \
  --shifts-out "$work/shifts.csv" --seed "$seed" --min-m "$min_m" --max-m "$max_m" --sigma-m "$sigma_m"
"$bin/mapctl" import --quiet --db "$db" "$work/shifted.geojson" > "$work/import.txt"

# 2. mapserver on a free loopback port with a vehicle and an operator token; merging only when
#    this script runs `mapctl merge` (--merge-interval-s 0), so each pass sees all five drives.
source "$here/mapserver_lib.sh"
start_mapserver mrclam "$db" "$work"

for round in $(seq "$rounds"); do
  # 3. The five robots, one after the other, push their observations.
  for n in 1 2 3 4 5; do
    out="$work/round$round/robot$n"
    rm -rf "$out"; mkdir -p "$work/round$round"
    "$bin/localizer" run --quiet --drive "$data/mrclam1_robot$n" --out "$out" --map "$url" --push \
      --vehicle-id "robot$n" --drive-id "mrclam1_robot$n-round$round" --token "$vehicle_token" \
      > "$out.log" 2>&1 || fail "localizer robot $n failed: $(tail -3 "$out.log")"
  done
  # 4. One merge pass, then approve the proposed refinements and moves. Additions and
  #    retirements are left pending (the 15 landmarks are all there) and counted.
  "$bin/mapctl" merge --db "$db" > "$work/round$round/merge.txt" 2>&1 || fail "mapctl merge failed"
  curl -sf "${auth[@]}" "$url/api/v1/changes?status=pending&format=json" > "$work/round$round/pending.json"
  for id in $("$py" -c '
import json, sys
for c in json.load(open(sys.argv[1])).get("changes", []):
    if c["kind"] in ("CHANGE_KIND_REFINE", "CHANGE_KIND_MOVE"): print(c["id"])' "$work/round$round/pending.json"); do
    curl -sf -X POST "${auth[@]}" "$url/api/v1/changes/$id/approve?comment=mrclam-experiment&format=json" \
      > /dev/null || fail "approving change $id failed"
  done
done

# 5. Export and compare with the Vicon positions.
curl -sf "${auth[@]}" "$url/api/v1/changes?status=all&format=json" > "$work/changes.json"
"$bin/mapctl" export --db "$db" --out "$work/merged.geojson" > /dev/null
"$py" "$here/mrclam_compare.py" --truth "$truth" --prior "$work/shifted.geojson" \
  --merged "$work/merged.geojson" --changes "$work/changes.json" --summary-out "$work/summary.json" \
  --drive-landmarks "$work"/round1/robot?/landmarks.geojson \
  | tee "$work/table.md"
# 6. Bias or noise: the records against Vicon (mapdb/MERGE.md, "Measured on real data").
"$py" "$here/mrclam_diagnose.py" "$work" "$truth" > "$work/diagnosis.md" || fail "mrclam_diagnose.py failed"
echo "diagnosis: $work/diagnosis.md"
echo "work folder: $work"
