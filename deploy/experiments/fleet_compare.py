#!/usr/bin/python3
"""Compares the merged map of the simulated fleet experiment (deploy/experiments/fleet.sh) with
the simulator's true world and prints the table of issue 7.

Inputs: world.geojson (truth: every landmark with in_prior_map / moved_after_survey, parked
objects as polygons), map.geojson (the prior map with its errors; landmarks gone from the world are
only there), the merged map (mapctl export --include-inactive: state active / retired) and the
drive folders (truth.csv in the drive's local frame, drive.json origin and lidar range).

Which landmarks a drive could see is decided from the truth, not from what the localizer reported:
a point landmark (pole, tree, corner) is "in view" of a drive when, at two or more truth poses
(sampled every --sample-s), it lies within the lidar's range and the straight line from the vehicle
to it crosses no opaque surface of the true world (building walls, walls, parked objects; fences,
curbs and guard rails let the sensors through, as in the simulator) closer than 0.3 m before it.
Moving traffic is not modelled here. A landmark "in range but occluded" of a drive is within the
range of the localizer's negative-evidence check (--neg-range-m) at some pose and never in view in
that drive.

Figures (point classes only; lines are not merged, mapdb/MERGE.md):
  added:    missing-from-the-prior landmarks in view of >= --min-drives-add drives and farther than
            --absorb-m from every prior landmark of their class (a candidate within it is that
            landmark to the merge: mostly building corners next to a vertex the map has), matched
            by an active fleet landmark of their class within --match-m (one to one, nearest
            first); also the share over all missing landmarks in view of that many drives;
  retired:  landmarks gone from the world whose map position was in view of >= --min-drives-retire
            drives (nothing there to see; the line of sight is what matters), retired in the merge;
  moved:    landmarks moved after the survey, in view of >= --min-drives-move drives: distance of
            the merged position from the true one (target <= 0.3 m);
  error:    landmarks in the prior, in the world, not moved, in view of >= --min-drives-refine drives
            (the merge refines from two observations): mean distance to the truth in the prior and
            in the merged map (target: at least halved); also for those in view of >= 1 drive;
  occluded: present landmarks in range but occluded in some drive and never in view in any:
            share retired (target < 2 %); also the share of all present landmarks in view retired.
"""

import argparse
import csv
import json
import math
import sys

import numpy as np
from scipy.spatial import cKDTree

POINT_CLASSES = ("pole", "tree", "corner")
OPAQUE_LINE_CLASSES = ("wall",)  # Building walls and walls; fences, curbs, guard rails let rays pass.


class LocalFrame:
    """East/north metres around an origin on the WGS84 ellipsoid (first order: the curvature
    radii at the origin; over the 1 km world the error is a few centimetres)."""

    def __init__(self, lat0, lon0):
        a, e2 = 6378137.0, 6.69437999014e-3
        s = math.sin(math.radians(lat0))
        self.m_per_deg_lat = math.radians(1.0) * a * (1 - e2) / (1 - e2 * s * s) ** 1.5
        self.m_per_deg_lon = math.radians(1.0) * a / math.sqrt(1 - e2 * s * s) * math.cos(math.radians(lat0))
        self.lat0, self.lon0 = lat0, lon0

    def to_m(self, lon, lat):
        return np.array([(lon - self.lon0) * self.m_per_deg_lon, (lat - self.lat0) * self.m_per_deg_lat])


def load_features(path):
    with open(path) as f:
        return json.load(f)["features"]


def point_of(frame, feature):
    lon, lat = feature["geometry"]["coordinates"][:2]
    return frame.to_m(lon, lat)


def opaque_segments(frame, world):
    segs = []
    for f in world:
        p, g = f["properties"], f["geometry"]
        if p.get("landmark") is False and g["type"] == "Polygon":
            ring = [frame.to_m(c[0], c[1]) for c in g["coordinates"][0]]
        elif p.get("class") in OPAQUE_LINE_CLASSES and g["type"] == "LineString":
            ring = [frame.to_m(c[0], c[1]) for c in g["coordinates"]]
        else:
            continue
        for a, b in zip(ring[:-1], ring[1:]):
            segs.append((a[0], a[1], b[0], b[1]))
    return np.array(segs, dtype=float).reshape(-1, 4)


def read_truth(drive, frame, sample_s):
    with open(f"{drive}/drive.json") as f:
        info = json.load(f)
    origin = LocalFrame(info["origin"]["lat"], info["origin"]["lon"])
    lidar_range = max((s.get("max_range_m", 0.0) for s in info["sensors"] if s["type"] == "lidar"), default=0.0)
    poses, next_t = [], -1e9
    with open(f"{drive}/truth.csv") as f:
        for row in csv.DictReader(f):
            t = float(row["t"])
            if t + 1e-9 < next_t:
                continue
            next_t = t + sample_s
            poses.append((float(row["east"]), float(row["north"])))
    xy = np.array(poses)
    # Drive frame (transverse Mercator at the drive's origin) -> the comparison frame: the same
    # first-order mapping through WGS84.
    lon = origin.lon0 + xy[:, 0] / origin.m_per_deg_lon
    lat = origin.lat0 + xy[:, 1] / origin.m_per_deg_lat
    return np.stack(frame.to_m(lon, lat), axis=1), lidar_range


def visibility(poses, targets, segs, range_m, neg_range_m, margin_m=0.3):
    """Per target: number of poses with a clear line of sight within range_m, and whether it was
    within neg_range_m of some pose."""
    seen = np.zeros(len(targets), dtype=int)
    near = np.zeros(len(targets), dtype=bool)
    if len(targets) == 0:
        return seen, near
    ttree = cKDTree(targets)
    mids = 0.5 * (segs[:, :2] + segs[:, 2:])
    half = 0.5 * np.hypot(segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1])
    stree = cKDTree(mids)
    max_half = half.max() if len(half) else 0.0
    for p in poses:
        idx = np.array(ttree.query_ball_point(p, max(range_m, neg_range_m)), dtype=int)
        if idx.size == 0:
            continue
        d = np.hypot(*(targets[idx] - p).T)
        near[idx[d <= neg_range_m]] = True
        idx = idx[d <= range_m]
        if idx.size == 0:
            continue
        sidx = np.array(stree.query_ball_point(p, range_m + max_half), dtype=int)
        if sidx.size == 0:
            seen[idx] += 1
            continue
        s = segs[sidx]
        q = targets[idx]                        # (n, 2)
        r = q - p                               # ray p -> q
        a, b = s[:, :2], s[:, 2:]
        e = b - a                               # (m, 2)
        denom = r[:, None, 0] * e[None, :, 1] - r[:, None, 1] * e[None, :, 0]
        ap = a[None, :, :] - p[None, None, :]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (ap[..., 0] * e[None, :, 1] - ap[..., 1] * e[None, :, 0]) / denom
            u = (ap[..., 0] * r[:, None, 1] - ap[..., 1] * r[:, None, 0]) / denom
        dist = np.hypot(r[:, 0], r[:, 1])
        t_max = 1.0 - margin_m / np.maximum(dist, 1e-9)
        hit = (np.abs(denom) > 1e-12) & (t >= 0) & (t <= t_max[:, None]) & (u >= 0) & (u <= 1)
        seen[idx[~hit.any(axis=1)]] += 1
    return seen, near


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--world", required=True)
    ap.add_argument("--prior", required=True)
    ap.add_argument("--merged", required=True, help="mapctl export --include-inactive of the merged map")
    ap.add_argument("--drives", nargs="+", required=True)
    ap.add_argument("--changes", help="GET /api/v1/changes?status=all&format=json, for the counts")
    ap.add_argument("--summary-out")
    ap.add_argument("--sample-s", type=float, default=1.0)
    ap.add_argument("--neg-range-m", type=float, default=36.0, help="range of the negative-evidence check")
    ap.add_argument("--match-m", type=float, default=1.0)
    ap.add_argument("--min-drives-add", type=int, default=3)
    ap.add_argument("--absorb-m", type=float, default=1.0,
                    help="the merge's existing_landmark_radius_m: missing landmarks this close to a prior one are not counted")
    ap.add_argument("--min-drives-retire", type=int, default=3)
    ap.add_argument("--min-drives-move", type=int, default=2)
    ap.add_argument("--min-drives-refine", type=int, default=2)
    ap.add_argument("--title", default="")
    args = ap.parse_args()

    world, prior, merged = load_features(args.world), load_features(args.prior), load_features(args.merged)
    if not world or not prior:
        sys.exit("fleet_compare: empty world or prior map")
    with open(f"{args.drives[0]}/drive.json") as f:
        origin = json.load(f)["origin"]
    frame = LocalFrame(origin["lat"], origin["lon"])

    def points(features, keep):
        out = {}
        for f in features:
            p = f["properties"]
            if f["geometry"]["type"] == "Point" and p.get("class") in POINT_CLASSES and keep(p):
                out[p.get("id") or f.get("id")] = (p["class"], point_of(frame, f), p)
        return out

    truth = points(world, lambda p: p.get("landmark") is not False)
    prior_pts = points(prior, lambda p: True)
    merged_pts = points(merged, lambda p: True)
    gone = {k: v for k, v in prior_pts.items() if k not in truth}
    segs = opaque_segments(frame, world)

    # Targets: true positions of world landmarks, map positions of the gone ones.
    keys = list(truth) + list(gone)
    targets = np.array([truth[k][1] for k in truth] + [gone[k][1] for k in gone]).reshape(-1, 2)
    n_view = np.zeros(len(keys), dtype=int)
    n_occluded = np.zeros(len(keys), dtype=int)
    drive_rows = []
    for d in args.drives:
        poses, lidar_range = read_truth(d, frame, args.sample_s)
        if lidar_range <= 0:
            sys.exit(f"fleet_compare: {d}: no lidar range in drive.json")
        seen, near = visibility(poses, targets, segs, lidar_range, args.neg_range_m)
        in_view = seen >= 2
        n_view += in_view
        n_occluded += near & ~in_view
        length = float(np.sum(np.hypot(*np.diff(poses, axis=0).T))) if len(poses) > 1 else 0.0
        drive_rows.append({"drive": d.rstrip("/").split("/")[-1], "length_m": round(length, 1),
                           "landmarks_in_view": int(in_view.sum())})
    view = dict(zip(keys, n_view))
    occl = dict(zip(keys, n_occluded))

    def active(k):
        return k in merged_pts and merged_pts[k][2].get("state", "active") == "active"

    def retired(k):
        return k in merged_pts and merged_pts[k][2].get("state") == "retired"

    # Added: missing landmarks vs active fleet landmarks of the class (one to one, nearest first).
    fleet = [(k, v) for k, v in merged_pts.items() if str(k).startswith("fleet:") and v[2].get("state") == "active"]
    missing = [k for k, v in truth.items() if v[2].get("in_prior_map") is False]
    pairs = []
    for mk in missing:
        for fk, fv in fleet:
            if fv[0] == truth[mk][0]:
                d = float(np.linalg.norm(fv[1] - truth[mk][1]))
                if d <= args.match_m:
                    pairs.append((d, mk, fk))
    pairs.sort()
    used_m, used_f, add_err = set(), set(), {}
    for d, mk, fk in pairs:
        if mk in used_m or fk in used_f:
            continue
        used_m.add(mk)
        used_f.add(fk)
        add_err[mk] = d
    prior_by_class = {c: cKDTree(np.array([v[1] for v in prior_pts.values() if v[0] == c]).reshape(-1, 2))
                      for c in POINT_CLASSES if any(v[0] == c for v in prior_pts.values())}

    def near_prior(k):
        tree = prior_by_class.get(truth[k][0])
        return tree is not None and tree.query(truth[k][1])[0] <= args.absorb_m

    missing_in_view_all = [k for k in missing if view[k] >= args.min_drives_add]
    missing_eligible = [k for k in missing_in_view_all if not near_prior(k)]
    added_eligible = [k for k in missing_eligible if k in add_err]
    added_in_view_all = [k for k in missing_in_view_all if k in add_err]
    added_any = [k for k in missing if k in add_err]
    false_adds = [fk for fk, _ in fleet if fk not in used_f]

    gone_eligible = [k for k in gone if view[k] >= args.min_drives_retire]
    gone_retired = [k for k in gone_eligible if retired(k)]
    gone_retired_any = [k for k in gone if retired(k)]

    moved = [k for k, v in truth.items() if v[2].get("moved_after_survey") is True and k in prior_pts]
    moved_eligible = [k for k in moved if view[k] >= args.min_drives_move]
    moved_err = {k: float(np.linalg.norm(merged_pts[k][1] - truth[k][1])) for k in moved_eligible if active(k)}
    moved_prior_err = {k: float(np.linalg.norm(prior_pts[k][1] - truth[k][1])) for k in moved_eligible}

    matched = [k for k, v in truth.items() if k in prior_pts and v[2].get("moved_after_survey") is not True
               and view[k] >= args.min_drives_refine and active(k)]
    matched_one = [k for k, v in truth.items() if k in prior_pts and v[2].get("moved_after_survey") is not True
                   and view[k] >= 1 and active(k)]
    err_prior_one = [float(np.linalg.norm(prior_pts[k][1] - truth[k][1])) for k in matched_one]
    err_merged_one = [float(np.linalg.norm(merged_pts[k][1] - truth[k][1])) for k in matched_one]
    err_prior = [float(np.linalg.norm(prior_pts[k][1] - truth[k][1])) for k in matched]
    err_merged = [float(np.linalg.norm(merged_pts[k][1] - truth[k][1])) for k in matched]
    refined = [k for k in matched if np.linalg.norm(merged_pts[k][1] - prior_pts[k][1]) > 1e-4]

    present = [k for k in truth if k in prior_pts]
    occluded = [k for k in present if occl[k] >= 1 and view[k] == 0]
    occluded_retired = [k for k in occluded if retired(k)]
    present_in_view = [k for k in present if view[k] >= 1]
    present_retired = [k for k in present if retired(k)]

    def share(a, b):
        return len(a) / len(b) if b else float("nan")

    def mean(v):
        return float(np.mean(v)) if len(v) else float("nan")

    changes = {}
    if args.changes:
        with open(args.changes) as f:
            for c in json.load(f).get("changes", []):
                key = (c.get("kind", "?").replace("CHANGE_KIND_", "").lower(),
                       c.get("status", "?").replace("CHANGE_STATUS_", "").lower())
                changes["/".join(key)] = changes.get("/".join(key), 0) + 1

    ratio = mean(err_merged) / mean(err_prior) if err_prior else float("nan")
    summary = {
        "drives": drive_rows,
        "missing": len(missing), "missing_in_view": len(missing_eligible), "added": len(added_eligible),
        "added_share": share(added_eligible, missing_eligible), "added_any": len(added_any),
        "missing_in_view_near_prior": len(missing_in_view_all) - len(missing_eligible),
        "added_share_with_near_prior": share(added_in_view_all, missing_in_view_all),
        "added_error_mean_m": mean([add_err[k] for k in added_any]), "false_additions": len(false_adds),
        "gone": len(gone), "gone_in_view": len(gone_eligible), "retired": len(gone_retired),
        "retired_share": share(gone_retired, gone_eligible), "retired_any": len(gone_retired_any),
        "moved": len(moved), "moved_in_view": len(moved_eligible), "moved_found": len(moved_err),
        "moved_within_0_3m": sum(1 for e in moved_err.values() if e <= 0.3),
        "moved_error_mean_m": mean(list(moved_err.values())),
        "moved_error_max_m": max(moved_err.values()) if moved_err else float("nan"),
        "moved_prior_error_mean_m": mean(list(moved_prior_err.values())),
        "matched": len(matched), "refined": len(refined), "error_prior_mean_m": mean(err_prior),
        "error_merged_mean_m": mean(err_merged), "error_ratio": ratio,
        "matched_one_drive": len(matched_one), "error_prior_mean_one_drive_m": mean(err_prior_one),
        "error_merged_mean_one_drive_m": mean(err_merged_one),
        "occluded": len(occluded), "occluded_retired": len(occluded_retired),
        "occluded_retired_share": share(occluded_retired, occluded),
        "present_in_view": len(present_in_view), "present_retired": len(present_retired),
        "present_retired_share": share(present_retired, present_in_view),
        "changes": changes,
    }
    if args.summary_out:
        with open(args.summary_out, "w") as f:
            json.dump(summary, f, indent=1)

    def pct(x):
        return "-" if x != x else f"{100 * x:.0f} %"

    def m(x):
        return "-" if x != x else f"{x:.3f} m"

    s = summary
    if args.title:
        print(f"### {args.title}\n")
    print("| drive | length (m) | point landmarks in view |")
    print("|---|---|---|")
    for r in drive_rows:
        print(f"| {r['drive']} | {r['length_m']:.0f} | {r['landmarks_in_view']} |")
    print()
    print("| quantity | target | measured |")
    print("|---|---|---|")
    print(f"| missing landmarks added (in view of >= {args.min_drives_add} drives) | >= 80 % | "
          f"{pct(s['added_share'])} ({s['added']} of {s['missing_in_view']}; with the "
          f"{s['missing_in_view_near_prior']} within {args.absorb_m:g} m of a prior landmark of their class "
          f"{pct(s['added_share_with_near_prior'])}; {s['added_any']} of {s['missing']} "
          f"in all, mean error {m(s['added_error_mean_m'])}; {s['false_additions']} false additions) |")
    print(f"| removed landmarks retired (in view of >= {args.min_drives_retire} drives) | >= 80 % | "
          f"{pct(s['retired_share'])} ({s['retired']} of {s['gone_in_view']}; {s['retired_any']} of {s['gone']} in all) |")
    print(f"| moved landmarks within 0.3 m (in view of >= {args.min_drives_move} drives) | all | "
          f"{s['moved_within_0_3m']} of {s['moved_in_view']} (mean {m(s['moved_error_mean_m'])}, max "
          f"{m(s['moved_error_max_m'])}; prior {m(s['moved_prior_error_mean_m'])}) |")
    print(f"| mean position error of matched landmarks (in view of >= {args.min_drives_refine} drives) | halved | "
          f"{m(s['error_prior_mean_m'])} -> {m(s['error_merged_mean_m'])} (x{s['error_ratio']:.2f}; {s['matched']} "
          f"landmarks, {s['refined']} changed; in view of >= 1: {m(s['error_prior_mean_one_drive_m'])} -> "
          f"{m(s['error_merged_mean_one_drive_m'])}, {s['matched_one_drive']}) |")
    print(f"| occluded landmarks wrongly retired | < 2 % | {pct(s['occluded_retired_share'])} "
          f"({s['occluded_retired']} of {s['occluded']}; all present landmarks in view: {s['present_retired']} of "
          f"{s['present_in_view']}) |")
    if changes:
        print("\nchanges: " + ", ".join(f"{k} {v}" for k, v in sorted(changes.items())))


if __name__ == "__main__":
    main()
