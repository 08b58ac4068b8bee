#!/usr/bin/python3
"""Shifted copy of the MRCLAM 15-landmark map (issue 7, "The fleet experiment", real data).

Each point landmark is moved by a distance drawn uniformly from [min_m, max_m] in a direction
drawn uniformly from [0, 2 pi), both from a fixed seed, in the map's local east/north frame
(metres per degree of the WGS84 ellipsoid at the landmark's latitude). Writes the shifted
drive-log map GeoJSON and a CSV of the shifts (id, dx_east_m, dy_north_m, shift_m).
"""
import argparse
import json
import math
import random
import sys


def metres_per_degree(lat_deg):
    # WGS84 meridian and parallel arc lengths per degree (series to 3 terms).
    phi = math.radians(lat_deg)
    m_lat = 111132.92 - 559.82 * math.cos(2 * phi) + 1.175 * math.cos(4 * phi)
    m_lon = 111412.84 * math.cos(phi) - 93.5 * math.cos(3 * phi)
    return m_lat, m_lon


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--map", required=True, help="drive-log map GeoJSON (truth)")
    p.add_argument("--out", required=True, help="shifted GeoJSON to write")
    p.add_argument("--shifts-out", required=True, help="CSV of the shifts to write")
    p.add_argument("--seed", type=int, default=7)
    p.add_argument("--min-m", type=float, default=0.3)
    p.add_argument("--max-m", type=float, default=0.5)
    p.add_argument("--sigma-m", type=float, default=0.4,
                   help="1-sigma the shifted map claims (the prior's error scale; <= 0: keep the original)")
    a = p.parse_args()
    if not (0.0 <= a.min_m <= a.max_m):
        sys.exit("mrclam_shift_map: need 0 <= --min-m <= --max-m")
    with open(a.map) as f:
        fc = json.load(f)
    rng = random.Random(a.seed)
    rows = []
    for feat in fc.get("features", []):
        g = feat.get("geometry") or {}
        if g.get("type") != "Point":
            continue
        lon, lat = g["coordinates"][0], g["coordinates"][1]
        dist_m = rng.uniform(a.min_m, a.max_m)
        heading_rad = rng.uniform(0.0, 2.0 * math.pi)
        dx_east_m, dy_north_m = dist_m * math.cos(heading_rad), dist_m * math.sin(heading_rad)
        m_lat, m_lon = metres_per_degree(lat)
        g["coordinates"] = [lon + dx_east_m / m_lon, lat + dy_north_m / m_lat]
        props = feat.setdefault("properties", {})
        if "x_m" in props:
            props["x_m"] += dx_east_m
        if "y_m" in props:
            props["y_m"] += dy_north_m
        # A prior that says how wrong it is; the Vicon sigma (< 1 mm) would claim a survey.
        if a.sigma_m > 0.0:
            props["sigma"] = a.sigma_m
            props.pop("sigma_x_m", None)
            props.pop("sigma_y_m", None)
        props["source"] = "shifted copy (seed %d, %.2f-%.2f m)" % (a.seed, a.min_m, a.max_m)
        rows.append((str(props.get("id")), dx_east_m, dy_north_m, dist_m))
    if not rows:
        sys.exit("mrclam_shift_map: no point landmarks in " + a.map)
    with open(a.out, "w") as f:
        json.dump(fc, f, indent=1)
    with open(a.shifts_out, "w") as f:
        f.write("id,dx_east_m,dy_north_m,shift_m\n")
        for r in rows:
            f.write("%s,%.4f,%.4f,%.4f\n" % r)


if __name__ == "__main__":
    main()
