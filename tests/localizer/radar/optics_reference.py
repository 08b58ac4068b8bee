#!/usr/bin/python3
"""Reference OPTICS for tests/localizer/radar/optics_test.cc: scikit-learn's sklearn.cluster.OPTICS.

Usage: optics_reference.py POINTS_CSV OUT_CSV MIN_SAMPLES MAX_EPS XI
POINTS_CSV: header `x,y`, one point per row. OUT_CSV: header
`ordering,reachability,core_distance,predecessor,label`; row i holds ordering_[i] and, for point
index i, reachability_[i], core_distances_[i], predecessor_[i] and labels_[i] (xi method with
predecessor_correction=False, see localizer/radar/optics.h). Exit status 3: scikit-learn missing.
"""
import sys

try:
    import numpy as np
    from sklearn.cluster import OPTICS
except ImportError as e:  # The test fails on this: the reference is required.
    sys.stderr.write("optics_reference.py: scikit-learn/numpy not importable: %s\n" % e)
    sys.exit(3)


def main():
    points_csv, out_csv = sys.argv[1], sys.argv[2]
    min_samples, max_eps, xi = int(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5])
    X = np.loadtxt(points_csv, delimiter=",", skiprows=1, ndmin=2)
    model = OPTICS(min_samples=min_samples, max_eps=max_eps, metric="minkowski", p=2,
                   cluster_method="xi", xi=xi, predecessor_correction=False)
    model.fit(X)
    with open(out_csv, "w") as f:
        f.write("ordering,reachability,core_distance,predecessor,label\n")
        for i in range(X.shape[0]):
            f.write("%d,%.17g,%.17g,%d,%d\n" % (model.ordering_[i], model.reachability_[i],
                                                 model.core_distances_[i], model.predecessor_[i],
                                                 model.labels_[i]))


if __name__ == "__main__":
    main()
