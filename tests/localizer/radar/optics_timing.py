#!/usr/bin/python3
"""Times scikit-learn's OPTICS fit on a points CSV (for localizer/radar/bench/features_bench.cc).

Usage: optics_timing.py POINTS_CSV MIN_SAMPLES MAX_EPS. Prints the best of 5 fits in ms.
"""
import sys
import time

import numpy as np
from sklearn.cluster import OPTICS

X = np.loadtxt(sys.argv[1], delimiter=",", skiprows=1, ndmin=2)
best = float("inf")
for _ in range(5):
    start = time.perf_counter()
    OPTICS(min_samples=int(sys.argv[2]), max_eps=float(sys.argv[3]), cluster_method="xi").fit(X)
    best = min(best, time.perf_counter() - start)
print("%.3f" % (best * 1000.0))
