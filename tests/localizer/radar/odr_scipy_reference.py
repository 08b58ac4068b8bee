#!/usr/bin/python3
"""Reference ODR of the radar Doppler model with scipy.odr (ODRPACK), for odr_test.cc.

Usage: odr_scipy_reference.py IN.csv OUT.json
IN.csv columns: azimuth_rad, velocity_mps, sensor_x_m, sensor_y_m, sigma_azimuth_rad,
sigma_velocity_mps; the first line is the start (omega, vx, vy) as "start,w,vx,vy".
The model is y = (x_j sin(theta) - y_j cos(theta)) omega + cos(theta) vx + sin(theta) vy with
errors in theta (weight 1/sigma_theta^2) and y (1/sigma_y^2); x_j, y_j are fixed inputs.
"""
import json
import sys

import numpy as np
from scipy import odr


def model(beta, x):
    th, sx, sy = x
    return (sx * np.sin(th) - sy * np.cos(th)) * beta[0] + np.cos(th) * beta[1] + np.sin(th) * beta[2]


def jac_beta(beta, x):
    th, sx, sy = x
    return np.vstack([sx * np.sin(th) - sy * np.cos(th), np.cos(th), np.sin(th)])


def jac_x(beta, x):
    th, sx, sy = x
    vsx = beta[1] - beta[0] * sy
    vsy = beta[2] + beta[0] * sx
    return np.vstack([-np.sin(th) * vsx + np.cos(th) * vsy, beta[0] * np.sin(th), -beta[0] * np.cos(th)])


def main():
    lines = open(sys.argv[1]).read().strip().splitlines()
    start = [float(v) for v in lines[0].split(",")[1:]]
    rows = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    th, y, sx, sy, s_th, s_y = rows.T
    n = len(y)
    x = np.vstack([th, sx, sy])
    wd = np.vstack([1.0 / s_th**2, np.ones(n), np.ones(n)])
    ifixx = np.vstack([np.ones(n, dtype=int), np.zeros(n, dtype=int), np.zeros(n, dtype=int)])
    data = odr.Data(x, y, wd=wd, we=1.0 / s_y**2)
    m = odr.Model(model, fjacb=jac_beta, fjacd=jac_x)
    solver = odr.ODR(data, m, beta0=start, ifixx=ifixx, maxit=1000, sstol=1e-15, partol=1e-15)
    solver.set_job(fit_type=0, deriv=3)  # Explicit ODR, user derivatives (not checked).
    out = solver.run()
    json.dump({"beta": list(out.beta), "cov_beta": np.asarray(out.cov_beta).tolist(),
               "res_var": float(out.res_var), "sd_beta": list(out.sd_beta),
               "info": int(out.info), "stopreason": list(out.stopreason)},
              open(sys.argv[2], "w"))


if __name__ == "__main__":
    main()
