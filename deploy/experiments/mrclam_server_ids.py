#!/usr/bin/python3
"""Copies of the MRCLAM drives whose landmark barcodes name the map service's landmark ids.

The localizer associates an observation that carries an identity (landmarks.csv `id`) with the
map landmark of that id. Served over HTTP, a map landmark's id is the map service's landmark id
(1..15 here), while the barcodes name the drive-log ids (MRCLAM subjects 6..20, kept by the
service as provenance source ids), so the identities would match the wrong landmarks. This
rewrites the `id` column through the table `properties.id -> properties.landmark_id` of a
`mapctl export`; the other files of the drive are linked, drive.json and map.geojson copied.
"""
import argparse
import csv
import json
import os
import shutil
import sys


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--export", required=True, help="mapctl export of the served map")
    p.add_argument("--drive", required=True, help="drive folder (rl-drive/1)")
    p.add_argument("--out", required=True, help="drive folder to write")
    a = p.parse_args()
    with open(a.export) as f:
        table = {str(feat["properties"]["id"]): str(feat["properties"]["landmark_id"])
                 for feat in json.load(f)["features"]
                 if "id" in feat.get("properties", {}) and "landmark_id" in feat["properties"]}
    if not table:
        sys.exit("mrclam_server_ids: no id/landmark_id pairs in " + a.export)
    os.makedirs(a.out, exist_ok=True)
    for name in os.listdir(a.drive):
        src, dst = os.path.join(os.path.abspath(a.drive), name), os.path.join(a.out, name)
        if os.path.lexists(dst):
            os.remove(dst)
        if name in ("drive.json", "map.geojson"):
            shutil.copyfile(src, dst)
        elif name != "landmarks.csv":
            os.symlink(src, dst)
    unknown = 0
    with open(os.path.join(a.drive, "landmarks.csv"), newline="") as fin, \
            open(os.path.join(a.out, "landmarks.csv"), "w", newline="") as fout:
        r = csv.DictReader(fin)
        if "id" not in (r.fieldnames or []):
            sys.exit("mrclam_server_ids: landmarks.csv has no id column")
        w = csv.DictWriter(fout, fieldnames=r.fieldnames, lineterminator="\n")
        w.writeheader()
        for row in r:
            if row["id"]:
                if row["id"] in table:
                    row["id"] = table[row["id"]]
                else:
                    row["id"] = ""  # Not a landmark of the served map: no identity.
                    unknown += 1
            w.writerow(row)
    if unknown:
        print("mrclam_server_ids: %d observations of ids not in the map lost their id" % unknown)


if __name__ == "__main__":
    main()
