#pragma once

// Realism statistics of a drive's radar stream, for putting the simulator beside real drives
// (drivesim compare): detections per scan and sensor, range and azimuth histograms, the static
// fraction, the Doppler residual spread of static detections under the reference motion, and
// the points per pole-like cluster of 400 ms of static detections (a DBSCAN grouping).

#include <string>
#include <vector>

#include "common/drive_data.h"

namespace rl::sim {

struct RealismOptions {
  double range_bin_m = 10.0, max_range_m = 100.0;
  double azimuth_bin_rad = 0.1745, max_azimuth_rad = 1.2217;  // 10 deg bins over +-70 deg.
  double min_speed_mps = 3.0;        // Doppler residuals only while moving at least this fast.
  double static_residual_mps = 0.3;  // Static detections for clustering: |residual| below this.
  double window_s = 0.4;             // Aggregation window (the paper's Sec. III-C, step 1).
  double cluster_eps_m = 0.6;        // DBSCAN neighbourhood.
  int cluster_min_points = 3;
  double pole_max_extent_m = 0.8;    // A cluster this compact is pole-like.
  int max_windows = 60;              // Cluster at most this many windows (spread over the drive).
};

struct SensorRealism {
  SensorId sensor;
  int scans = 0;
  double detections_per_scan = 0.0;
  double scan_rate_hz = 0.0;
  double residual_median_mps = 0.0;
  double residual_robust_std_mps = 0.0;  // 1.4826 * MAD.
  int residual_count = 0;
};

struct RealismStats {
  std::string name;
  int sensors = 0;
  int scans = 0;
  long detections = 0;
  double duration_s = 0.0;
  double mean_speed_mps = 0.0;
  double detections_per_scan = 0.0;      // Over all sensors.
  double static_fraction = 0.0;          // label == static (labelled detections only).
  double residual_robust_std_mps = 0.0;  // Median over the sensors.
  double residual_outlier_fraction = 0.0;  // |residual| > 0.5 m/s among static-labelled.
  double range_median_m = 0.0;
  std::vector<double> range_histogram;   // Fractions per bin.
  std::vector<double> azimuth_histogram;
  double points_per_pole_cluster = 0.0;  // Median.
  double pole_clusters_per_window = 0.0;
  std::vector<SensorRealism> per_sensor;
};

// `truth` must be sorted by time and carry vx and yaw_rate (vy optional).
RealismStats ComputeRealism(const std::string& name, const DriveInfo& info,
                            const std::vector<RadarScan>& scans, const std::vector<TruthSample>& truth,
                            const RealismOptions& options);

// Cluster sizes of a DBSCAN over points (eps, min_points); noise is left out.
std::vector<std::vector<int>> Dbscan(const std::vector<Eigen::Vector2d>& points, double eps_m, int min_points);

}  // namespace rl::sim
