#!/usr/bin/python3
"""MRCLAM merge diagnosis (issue 7): are the records' errors a bias common to all robots or noise
that averaging removes? Reads the work folder of mrclam_merge.sh (map.sqlite with the records the
merge fused, shifts.csv) and the Vicon map; prints per landmark the mean of the robots' estimates
against Vicon, the robot-to-robot scatter, the component along the landmark's own shift, per robot
the mean offset, and the regression of the errors on the shifts (mapdb/MERGE.md, MRCLAM).

usage: mrclam_diagnose.py WORK TRUTH_GEOJSON
"""
import json, math, sqlite3, sys, csv, statistics as st
import numpy as np
work = sys.argv[1]
truth_path = sys.argv[2]
def mpd(lat):
    phi = math.radians(lat)
    return (111132.92 - 559.82*math.cos(2*phi) + 1.175*math.cos(4*phi),
            111412.84*math.cos(phi) - 93.5*math.cos(3*phi))
truth = {}
for f in json.load(open(truth_path))["features"]:
    if f["geometry"]["type"] == "Point":
        truth[str(f["properties"]["id"])] = f["geometry"]["coordinates"]
lat0 = next(iter(truth.values()))[1]
mlat, mlon = mpd(lat0)
def en(lon, lat, ref):
    return np.array([(lon-ref[0])*mlon, (lat-ref[1])*mlat])
shifts = {r["id"]: np.array([float(r["dx_east_m"]), float(r["dy_north_m"])]) for r in csv.DictReader(open(f"{work}/shifts.csv"))}
db = sqlite3.connect(f"{work}/map.sqlite")
sid = {}
for lid, s in db.execute("select id, source_id from landmarks"):
    sid[lid] = s.split(":")[-1]
rows = db.execute("select o.landmark_id, o.lat_deg, o.lon_deg, o.cov_ee_m2, o.cov_nn_m2, o.num_detections, b.vehicle_id from fleet_observations o join observation_batches b on b.rowid=o.batch_seq").fetchall()
print("records", len(rows))
recs = []
for lid, lat, lon, cee, cnn, n, veh in rows:
    k = sid[lid]
    if k not in truth: continue
    e = en(lon, lat, truth[k])
    recs.append((k, veh, e, math.sqrt((cee+cnn)/2), n))
errs = np.array([r[2] for r in recs])
print(f"record error: mean |e| {np.mean(np.linalg.norm(errs,axis=1)):.3f} m, rms per axis {np.sqrt(np.mean(errs**2)):.3f} m, stated sigma median {np.median([r[3] for r in recs]):.3f} m")
# Per landmark: detection-weighted mean over ALL records (what averaging converges to), and spread.
print("| landmark | shift m | records | drives | mean error vector (e,n) m | |mean| m | rms scatter about mean m | scatter/sqrt(drives) m | mean error . shift / |shift| m |")
tot_bias=[]; tot_noise=[]; proj=[]
for k in sorted(truth, key=int):
    R = [r for r in recs if r[0]==k]
    if not R: continue
    E = np.array([r[2] for r in R]); w = np.array([r[4] for r in R], float)
    # Per drive mean (each robot's estimate), then across robots.
    drives = sorted(set(r[1] for r in R))
    per_drive = np.array([np.average(np.array([r[2] for r in R if r[1]==d]), axis=0, weights=[r[4] for r in R if r[1]==d]) for d in drives])
    m = per_drive.mean(axis=0)
    sc = np.sqrt(np.mean(np.sum((per_drive-m)**2,axis=1)))
    s = shifts[k]; p = m.dot(s)/np.linalg.norm(s) if np.linalg.norm(s) > 0 else 0.0
    tot_bias.append(np.linalg.norm(m)); tot_noise.append(sc/math.sqrt(len(drives))); proj.append(p)
    print(f"| {k} | {np.linalg.norm(s):.3f} | {len(R)} | {len(drives)} | ({m[0]:+.3f}, {m[1]:+.3f}) | {np.linalg.norm(m):.3f} | {sc:.3f} | {sc/math.sqrt(len(drives)):.3f} | {p:+.3f} |")
print(f"mean over landmarks: |mean of the 5 robots' estimates| {np.mean(tot_bias):.3f} m; robot-to-robot scatter / sqrt(5) {np.mean(tot_noise):.3f} m; component along the landmark's own shift {np.mean(proj):+.3f} m")
# Per robot: common offset over all its landmarks (a rigid pose bias of that robot).
print("| robot | landmarks | mean error vector m | |mean| m | rms error m |")
for d in sorted(set(r[1] for r in recs)):
    E = np.array([r[2] for r in recs if r[1]==d])
    m = E.mean(axis=0)
    print(f"| {d} | {len(E)} | ({m[0]:+.3f}, {m[1]:+.3f}) | {np.linalg.norm(m):.3f} | {np.sqrt(np.mean(np.sum(E**2,axis=1))):.3f} |")
# Correlation of record error with the shift field: regress mean error of each landmark on its shift and the mean shift of the map.
S = np.array([shifts[k] for k in sorted(truth, key=int) if any(r[0]==k for r in recs)])
M = np.array([np.average(np.array([r[2] for r in recs if r[0]==k]),axis=0) for k in sorted(truth, key=int) if any(r[0]==k for r in recs)])
ms = S.mean(axis=0)
print(f"mean shift of the map ({ms[0]:+.3f}, {ms[1]:+.3f}) m, |{np.linalg.norm(ms):.3f}|; mean of all landmarks' fleet errors ({M.mean(axis=0)[0]:+.3f}, {M.mean(axis=0)[1]:+.3f}) m")
X = np.hstack([S, np.ones((len(S),1))])
for ax in (0,1) if np.linalg.norm(S) > 0 else ():
    c,res,_,_ = np.linalg.lstsq(X, M[:,ax], rcond=None)
    pred = X@c; r2 = 1-np.sum((M[:,ax]-pred)**2)/np.sum((M[:,ax]-M[:,ax].mean())**2)
    print(f"axis {'en'[ax]}: fleet error = {c[0]:+.3f} shift_e {c[1]:+.3f} shift_n {c[2]:+.3f} m, R^2 {r2:.2f}")
