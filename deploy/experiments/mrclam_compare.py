#!/usr/bin/python3
"""Merged MRCLAM map against the Vicon landmark positions (issue 7, "The fleet experiment").

Matches landmarks by their drive-log id (properties.id: the MRCLAM subject number), measures
positions in a local east/north frame (metres per degree of WGS84 at the landmark's latitude),
prints one row per truth landmark and a summary, and writes the summary as JSON.
"""
import argparse
import csv
import json
import math
import statistics
import sys


def metres_per_degree(lat_deg):
    phi = math.radians(lat_deg)
    m_lat = 111132.92 - 559.82 * math.cos(2 * phi) + 1.175 * math.cos(4 * phi)
    m_lon = 111412.84 * math.cos(phi) - 93.5 * math.cos(3 * phi)
    return m_lat, m_lon


def points_by_id(path):
    with open(path) as f:
        fc = json.load(f)
    out = {}
    for feat in fc.get("features", []):
        g = feat.get("geometry") or {}
        props = feat.get("properties") or {}
        if g.get("type") == "Point" and props.get("id") is not None:
            out[str(props["id"])] = (g["coordinates"][0], g["coordinates"][1], props)
    return out


def distance_m(a, b):
    m_lat, m_lon = metres_per_degree(0.5 * (a[1] + b[1]))
    return math.hypot((a[0] - b[0]) * m_lon, (a[1] - b[1]) * m_lat)


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--truth", required=True)
    p.add_argument("--prior", required=True, help="the shifted map that was imported")
    p.add_argument("--merged", required=True, help="mapctl export after the merge")
    p.add_argument("--changes", required=True, help="GET /api/v1/changes?status=all&format=json")
    p.add_argument("--summary-out", required=True)
    p.add_argument("--target-m", type=float, default=0.05)
    p.add_argument("--drive-landmarks", nargs="*", default=[],
                   help="landmarks.geojson of the localizer runs (map_id = service landmark id)")
    a = p.parse_args()
    truth, prior, merged = points_by_id(a.truth), points_by_id(a.prior), points_by_id(a.merged)
    if not truth:
        sys.exit("mrclam_compare: no landmarks in " + a.truth)
    with open(a.changes) as f:
        changes = json.load(f).get("changes", [])
    # Landmark id in the map service -> drive-log id, from the export.
    source_of = {str(props.get("landmark_id")): i for i, (_, _, props) in merged.items()}
    kinds, evidence = {}, {}
    for c in changes:
        i = source_of.get(str(c.get("landmarkId")))
        if i is not None and c.get("status") == "CHANGE_STATUS_APPLIED":
            kinds.setdefault(i, []).append(c["kind"].replace("CHANGE_KIND_", "").lower())
            after = c.get("after") or {}
            evidence[i] = (after.get("evidence", {}).get("observationCount", "-"),
                           len(after.get("provenance", {}).get("driveIds", [])))
    # What each drive's localizer estimated, against Vicon: the input the merge fuses.
    per_drive = {}
    for path in a.drive_landmarks:
        with open(path) as f:
            for feat in json.load(f).get("features", []):
                props = feat.get("properties") or {}
                i = source_of.get(str(props.get("map_id")))
                if i is not None and i in truth and (feat.get("geometry") or {}).get("type") == "Point":
                    c = feat["geometry"]["coordinates"]
                    per_drive.setdefault(i, []).append(distance_m((c[0], c[1]), truth[i]))
    print("| landmark | shift m | merged error m | drive estimates: median error m | detections | drives | applied changes |")
    print("|---|---|---|---|---|---|---|")
    shifts, errors, missing = [], [], []
    for i in sorted(truth, key=lambda s: (len(s), s)):
        shift = distance_m(prior[i], truth[i]) if i in prior else float("nan")
        if i not in merged:
            missing.append(i)
            print("| %s | %.3f | missing | - | - | - | - |" % (i, shift))
            continue
        err = distance_m(merged[i], truth[i])
        shifts.append(shift)
        errors.append(err)
        d = per_drive.get(i, [])
        drive_err = "%.3f (%d)" % (statistics.median(d), len(d)) if d else "-"
        obs, drives = evidence.get(i, ("-", "-"))
        print("| %s | %.3f | %.3f | %s | %s | %s | %s |" % (
            i, shift, err, drive_err, obs, drives, ",".join(kinds.get(i, [])) or "-"))
    summary = {
        "landmarks": len(truth), "missing": missing,
        "shift_mean_m": statistics.mean(shifts) if shifts else None,
        "error_mean_m": statistics.mean(errors) if errors else None,
        "error_median_m": statistics.median(errors) if errors else None,
        "error_max_m": max(errors) if errors else None,
        "within_target": sum(1 for e in errors if e <= a.target_m),
        "target_m": a.target_m,
        "extra_landmarks": sorted(set(merged) - set(truth)),
        "drive_estimate_error_mean_m":
            statistics.mean([e for v in per_drive.values() for e in v]) if per_drive else None,
    }
    print("shift mean %.3f m; merged error mean %.3f m, median %.3f m, max %.3f m; "
          "%d of %d within %.2f m; %d missing, %d extra" % (
              summary["shift_mean_m"] or float("nan"), summary["error_mean_m"] or float("nan"),
              summary["error_median_m"] or float("nan"), summary["error_max_m"] or float("nan"),
              summary["within_target"], len(truth), a.target_m, len(missing),
              len(summary["extra_landmarks"])))
    if per_drive:
        print("single-drive estimates: mean error %.3f m" % summary["drive_estimate_error_mean_m"])
    with open(a.summary_out, "w") as f:
        json.dump(summary, f, indent=1)


if __name__ == "__main__":
    main()
