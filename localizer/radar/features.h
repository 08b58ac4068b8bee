#pragma once

// Radar landmark features of one aggregation window (paper Sec. III-C, Steps 2 and 3):
// pole-like OPTICS clusters become point features, MSAC lines on the remaining points become
// line features. Entry point of the feature extraction; Step 1 is aggregation.h.
//
//   AggregatedWindow window = AggregateWindow(scans, info, motion, t_end, {});
//   FeatureExtraction x = ExtractFeatures(window, FeatureOptions{});
//
// Frames: everything is in the vehicle frame at the window end (metres).

#include <vector>

#include <Eigen/Core>

#include "common/drive_data.h"
#include "common/landmark_class.h"
#include "common/segment.h"
#include "common/status.h"
#include "localizer/radar/aggregation.h"
#include "localizer/radar/features_corners.h"
#include "localizer/radar/line_msac.h"
#include "localizer/radar/optics.h"

namespace rl::radar {

// Which clusters are pole-like. The bounds scale with the expected scatter of the cluster's
// points (AggregatedPoint::position_sigma_m: sensor range/azimuth sigmas at the cluster's range
// and the motion-compensation error), so that no per-drive tuning is needed.
struct PointFeatureOptions {
  // Largest physical radius of a point landmark (m): a tree trunk with its bark, a lamp mast
  // with its base. Added in quadrature to the expected scatter.
  double max_object_radius_m = 0.3;
  // A cluster is pole-like when the standard deviation along its major axis is at most
  // max_extent_k_sigma * sqrt(sigma_expected^2 + max_object_radius_m^2 / 4).
  double max_extent_k_sigma = 1.5;
  // ... and its axes' standard deviations differ by at most this factor (sqrt of the covariance
  // eigenvalue ratio): rejects short wall pieces and car flanks.
  double max_elongation = 3.0;
  // Points of an xi cluster whose reachability exceeds this multiple of the cluster's median
  // reachability are not used (an xi cluster keeps the rising tail of the plot up to the next
  // steep up area), nor points farther than 3 expected sigmas plus the object radius from the
  // trimmed mean.
  double reachability_trim_factor = 2.5;
  // Isolation: a pole stands apart, a piece of a wall or of a car flank does not. Other points
  // within isolation_radius_m beyond the cluster's radius (3 expected sigmas plus the object
  // radius) may number at most max_isolation_share of the cluster's points (at least 2).
  double isolation_radius_m = 1.0;
  double max_isolation_share = 0.25;
  // Radar cross section of the cluster (mean dBsm of its points, where the detections carry
  // RCS) against the median RCS of the window's static points, which is the reference because
  // RCS calibration differs between radars and simulators: at least min_rcs_db above it and at
  // most max_rcs_db above it. The median is whatever dominates a window (walls and cars at
  // +4..+8 dBsm in the simulator, ground clutter at -13..-9 dBsm on RadarScenes), so a pole lies
  // 4-8 dB below it in the simulator but above it on real drives: a narrow band fitted to one RCS
  // model rejects the poles of another. The bounds are therefore wide physical margins, not
  // fitted values: min_rcs_db rejects returns 20x weaker than the typical one (kerb stones,
  // litter, clutter); max_rcs_db rejects clusters 10x stronger than it, the margin of a car
  // (10-20 dBsm) over a pole or tree (-5..+10 dBsm). Parked cars of the simulator (+2..+6 dB
  // above its window median) pass; the simulator-fitted bound was +1.5 dB (localizer/radar/
  // README.md). -inf / +inf disable a bound.
  double min_rcs_db = -13.0;
  double max_rcs_db = 10.0;
  // Point features farther than this from the vehicle origin (m) are not made: at 40 m the
  // azimuth noise alone spreads a pole's detections over 0.3-0.7 m, so the cluster mean is no
  // longer a useful measurement and far clusters are mostly mixtures (a tree with the hedge
  // behind it, two kerb scatterers).
  double max_range_m = 40.0;
  // Fewest points of a point feature after trimming. 6: the 4 RadarScenes radars give smaller
  // clusters than the 6 simulated ones (poles and trees 15-30 points there), and the
  // simulator-fitted 8 left 5 and 22 point features on the two RadarScenes drives (2942 of
  // seq. 108's examined clusters had fewer than 8 points; localizer/radar/README.md). Roadside
  // scatterers with one detection per scan are left to the scan and RCS tests.
  int min_points = 6;
  // Where the scans of the points are known: fewest distinct scans (any radar) whose detections
  // make the cluster. A landmark is seen again scan after scan; a chance agglomeration of
  // clutter, ghosts and weak scatterers comes from few scans. 1 disables the test.
  int min_scans = 3;
  // Floor of the point-feature position sigma (m).
  double min_sigma_m = 0.03;
  // Occlusion (where the detections' viewpoints are known): a pole or a trunk hides a sliver
  // behind it, a parked car, a container or a building hides everything behind its body. The
  // lines of sight of the window's detections (viewpoint to detection, all radars and scans)
  // are judged at their closest approach to the cluster mean, for detections that lie between
  // occlusion_min_depth_m and occlusion_max_depth_m beyond it: those passing within
  // occlusion_radius_m of the mean went through the object, those passing at
  // (occlusion_flank_inner_m, occlusion_flank_outer_m) beside it (either side) show how many
  // would be expected there. The cluster is rejected as an opaque extended object
  // (kOccludes) when the flanks predict at least occlusion_min_expected rays through the
  // object (scaled by the band widths) and at most occlusion_max_ratio of them are there.
  // occlusion_radius_m lies between a trunk's radius (0.3 m, max_object_radius_m) and half a
  // car's width (0.9 m); the flanks start beyond the other half of a car end face.
  bool occlusion_test = true;
  double occlusion_radius_m = 0.5;
  double occlusion_flank_inner_m = 1.0;
  double occlusion_flank_outer_m = 2.0;
  double occlusion_min_depth_m = 1.0;
  double occlusion_max_depth_m = 30.0;
  double occlusion_min_expected = 3.0;
  double occlusion_max_ratio = 0.25;

  Status Validate() const;
};

struct FeatureOptions {
  OpticsOptions optics;
  XiOptions xi;
  PointFeatureOptions points;
  LineMsacOptions lines;
  // Corner point features where two line features meet (features_corners.h).
  CornerFeatureOptions corners;
  // When true, the line inlier threshold is line_inlier_k_sigma times the median expected
  // position sigma of the window's points (derived from the sensors); else lines.inlier_threshold_m.
  bool derive_line_threshold = true;
  // Line features whose nearest point lies farther than this from the vehicle origin (m) are
  // dropped (far walls are seen at grazing angles by few detections with large azimuth error).
  double max_line_range_m = 40.0;
  // Relative RCS of a line (mean over its points against the window's median, dB; tests only
  // where the points carry RCS), with the same wide physical margins as the point features:
  // below min_line_rcs_db rows of weak kerb scatterers, above max_line_rcs_db returns 10x
  // stronger than the typical one (the flanks of a row of cars). The simulator-fitted +1.5 dB
  // also rejected the flanks of its parked cars (+10 dBsm against walls at +5) but removed 40 %
  // of the lines of the RadarScenes drives.
  double min_line_rcs_db = -8.0;
  double max_line_rcs_db = 10.0;
  double line_inlier_k_sigma = 2.0;
  double min_line_threshold_m = 0.2;

  // Keep every examined xi cluster with its outcome in FeatureExtraction::candidates (for
  // inspection and tuning; costs a copy of the members).
  bool keep_candidates = false;

  Status Validate() const;
};

// Per-point side information of the input points (each vector empty, or one entry per point).
struct PointAttributes {
  std::vector<double> rcs_dbsm;  // NaN where unknown.
  std::vector<int> scan_id;      // Which scan (sensor and scan time) a point came from: 0, 1, ...
  std::vector<int> sensor_id;    // Which radar.
  // Where the radar stood when it made the detection, in the frame of the positions: the line
  // of sight runs from here to the position (occlusion test).
  std::vector<Eigen::Vector2d> viewpoint;
};

// One radar landmark feature in the vehicle frame at the window end.
struct RadarFeature {
  ObservationKind kind = ObservationKind::kPoint;
  // kPoint: the cluster mean and its covariance (m^2).
  Eigen::Vector2d position_in_vehicle = Eigen::Vector2d::Zero();
  Eigen::Matrix2d position_covariance = Eigen::Matrix2d::Zero();
  // kLine: the segment, and the line n . p = rho (n = (cos phi, sin phi)) with the covariance
  // of (phi_rad, rho_m).
  Segment2 segment_in_vehicle;
  double line_phi_rad = 0.0;
  double line_rho_m = 0.0;
  Eigen::Matrix2d line_covariance = Eigen::Matrix2d::Zero();
  // One scalar 1-sigma position uncertainty (m): the major axis for points, the perpendicular
  // sigma at the segment's midpoint for lines (features.csv `sigma`).
  double sigma_m = 0.0;
  // The points that made the feature: indices into the input positions.
  std::vector<int> point_indices;
  int num_points() const { return static_cast<int>(point_indices.size()); }
  // Map classes the feature may be associated with (paper Sec. III-A): points with poles,
  // trees and corners, lines with walls, fences, curbs and guard rails.
  std::vector<LandmarkClass> compatible_classes;
};

const std::vector<LandmarkClass>& CompatibleClasses(ObservationKind kind);

// An examined xi cluster of Step 2 and why it was or was not made a point feature.
struct ClusterCandidate {
  enum class Outcome { kAccepted, kTooFewPoints, kTooLarge, kElongated, kWeak, kStrong, kTooFar, kNotIsolated, kFewScans, kOccludes };
  Outcome outcome = Outcome::kAccepted;
  std::vector<int> members;  // Trimmed members: indices into the input positions.
};
const char* OutcomeName(ClusterCandidate::Outcome outcome);

struct FeatureExtraction {
  std::vector<RadarFeature> features;
  int num_input_points = 0;
  int num_xi_clusters = 0;       // Clusters of the xi hierarchy.
  int num_point_features = 0;   // Clusters and corners.
  int num_corner_features = 0;  // Of which corners of two line features.
  int num_line_features = 0;
  int num_points_in_point_features = 0;
  int num_points_in_line_features = 0;
  double line_threshold_m = 0.0;  // The MSAC threshold used.
  std::vector<ClusterCandidate> candidates;  // Only with FeatureOptions::keep_candidates.
};

// Steps 2 and 3, then the corners of the line features, on positions with their expected 1-sigma scatter (same size) and, optionally,
// their RCS, scan and sensor (nullptr: none known).
FeatureExtraction ExtractFeatures(const std::vector<Eigen::Vector2d>& positions,
                                  const std::vector<double>& position_sigma_m,
                                  const FeatureOptions& options,
                                  const PointAttributes* attributes = nullptr);
// On the static points of a window; point_indices then index window.points.
FeatureExtraction ExtractFeatures(const AggregatedWindow& window, const FeatureOptions& options);

// The features.csv record of a feature at the window end time.
FeatureRecord ToFeatureRecord(const RadarFeature& feature, Timestamp t);

}  // namespace rl::radar
