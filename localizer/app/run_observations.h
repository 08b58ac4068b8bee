#pragma once

// What a vehicle tells the map service about a drive (proto/observation.proto, issue "fleet map
// maintenance"): observation batches built from the graph localizer's landmark states and the
// poses of the drive, one batch per batch_interval_s of drive time.
//   - associated: a landmark state associated to a map landmark -> its estimated position
//     (WGS84) and covariance (east/north, m^2), detections, first/last seen;
//   - candidates: a confirmed landmark state that matched no map landmark, with its class, or for a
//     radar feature (no class) its kind, point or line;
//   - negative evidence: a point map landmark (pole, tree, corner) that was in the field of view
//     and range of a sensor at some pose, not occluded by a map wall, fence or guard rail, with
//     the sensor's beam shown to have passed its place (require_free_space: a surface that sensor
//     observed lies beyond it on the line of sight), and that no landmark state was associated
//     to and no detection or state lies near (seen_radius_m).
// Each landmark state is reported once, when it has not been seen for settle_s (its estimate has
// left the sliding window) or at the end of the drive. Negative evidence is reported per pass
// (a run of poses with the landmark in view) once the pass ended settle_s ago.
//
// Frames: poses and landmarks in the drive's local frame m; sensor mountings in the vehicle
// frame (drive.json); the batches in WGS84. Times: unix = drive time + unix_offset_s.

#include <cmath>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "common/drive_data.h"
#include "common/geodesy.h"
#include "common/landmark_map.h"
#include "common/se2.h"
#include "common/status.h"
#include "localizer/slam/slam_types.h"
#include "proto/observation.pb.h"

namespace rl::app {

struct ObservationReportOptions {
  std::string vehicle_id;
  std::string drive_id;
  double unix_offset_s = 0.0;          // Unix time of drive time 0.
  // One batch per this much drive time. Longer: fewer, larger uploads, later on the server.
  double batch_interval_s = 10.0;
  // A landmark state is reported once it has not been observed for this long (its estimate
  // no longer changes) and a pass once it ended this long ago.
  double settle_s = 5.0;
  int min_candidate_observations = 3;  // Fewer: more transient objects proposed as landmarks.
  // Field-of-view checks run on poses this far apart (drive time). Shorter: finer passes, more CPU.
  double view_sample_interval_s = 0.5;
  // Poses whose position sigma (sqrt of the larger eigenvalue) is above this give no negative
  // evidence: with a wrong pose the landmark was not where the vehicle looked.
  double max_pose_sigma_m = 0.5;
  // A landmark counts as in view within this fraction of a sensor's max_range_m and its field of
  // view shrunk by fov_margin_rad on each side: at the edges detections are rare.
  double range_fraction = 0.6;
  double fov_margin_rad = 0.09;
  double min_range_m = 2.0;
  // In view again after this long out of view: a new pass.
  double pass_gap_s = 3.0;
  // A map landmark with any landmark state within this distance was detected, associated or
  // not (an ambiguous association is no evidence of absence).
  double seen_radius_m = 1.0;
  // A landmark counts as in view of a sensor only when the sensor saw through its place: a
  // surface it observed within free_space_window_s (a line, or a point within
  // free_space_point_tolerance_m of the line of sight) lies on the line of sight at least
  // free_space_beyond_m beyond the landmark (occupancy mapping: a miss is evidence only along a
  // ray that was traced; Thrun, Burgard, Fox, "Probabilistic Robotics", 2005, ch. 9). Without it
  // objects the map does not hold (parked cars, traffic, missing walls) make nearly every miss
  // (a fleet experiment: 96 of 97 records were for landmarks still there, mostly corners 30-36 m
  // away behind parked cars). A landmark with nothing observed behind it gives no evidence.
  bool require_free_space = true;
  double free_space_window_s = 1.0;
  double free_space_beyond_m = 0.5;
  double free_space_point_tolerance_m = 0.3;
  // Expected associations per second in view, by sensor type (the sensor model's prediction
  // behind NegativeEvidence.expected_detections; the merge reads P(miss | present) =
  // exp(-expected_detections)).
  double lidar_detections_per_s = 2.0;
  double radar_detections_per_s = 0.5;
  // The map prior F^map (paper Eq. 2) the localizer put on an associated point landmark:
  // sigma = hypot(the landmark's sigma or map_default_sigma_m, map_model_sigma_m), as
  // GraphLocalizerOptions::map_model_sigma_m and MapIndexOptions::default_sigma_m set it. An
  // associated estimate is reported without it (see AddAssociated), so that the merge does not
  // fuse the map's own position back into the map. false: the estimate as the localizer holds it.
  bool remove_map_prior = true;
  // An associated state observed again after it was reported (a state the localizer keeps for
  // the whole drive, e.g. a landmark whose identity the sensor reads) is reported again once it
  // settled, with the detections since the last report: one record per visit, each the estimate
  // of that visit's window. false: one record per state.
  bool report_each_visit = true;
  double map_model_sigma_m = 0.10;
  double map_default_sigma_m = 0.10;
  // A confirmed landmark state without a class (a radar point or line feature) is reported as a
  // candidate of kind point or line (proto LandmarkCandidate.kind), which the merge resolves to a
  // class by the map around it and agreeing classified candidates. false: only states with a
  // class (lidar, camera) are reported, as older vehicles do.
  bool report_unclassified_candidates = true;
  Status Validate() const;
};

// A sensor that can see point landmarks: mounting in the vehicle frame, field of view, range.
struct ViewSensor {
  SE2 T_vehicle_sensor;
  double fov_rad = 2.0 * M_PI;
  double max_range_m = 0.0;
  bool lidar = false;                  // Else radar.
};

// The radars and lidars of drive.json that have a range (radars also need fov_rad), restricted to
// the types the run uses.
std::vector<ViewSensor> ViewSensorsOf(const DriveInfo& info, bool use_radar, bool use_lidar);

struct ObservationReportCounts {
  int64_t batches = 0;
  int64_t associated = 0;
  int64_t candidates = 0;
  int64_t negative = 0;
  int64_t candidates_without_class = 0;  // Radar candidates, reported with their kind only.
  int64_t view_samples = 0;              // Poses checked for negative evidence.
  int64_t views_without_free_space = 0;  // Landmark views dropped: nothing observed behind it.
  int64_t map_prior_removed = 0;         // Associated points reported without their map prior.
};

class ObservationReporter {
 public:
  // revision_of(map landmark id) is the landmark's revision as the vehicle holds it.
  ObservationReporter(ObservationReportOptions options, const Projection& projection,
                      std::vector<ViewSensor> sensors,
                      std::function<int64_t(const std::string&)> revision_of);

  // The map landmarks in frame m (the list given to GraphLocalizer::SetMap).
  void SetMap(const std::vector<LocalMapLandmark>& map);
  // A pose of the drive (drive time t_s, frame m, covariance east/north/yaw).
  void AddPose(double t_s, const SE2& T_map_vehicle, const Eigen::Matrix3d& covariance);
  // Point detections of any sensor (vehicle frame) at a pose: a map landmark with a detection
  // within seen_radius_m was seen, whether or not the localizer associated it.
  void AddDetections(const SE2& T_map_vehicle, const std::vector<Eigen::Vector2d>& points_in_vehicle);
  // Surfaces a sensor observed at drive time t_s (vehicle frame; a point has a == b): the free
  // space evidence of require_free_space. lidar: from the lidar, else from a radar.
  struct SurfaceInVehicle {
    Eigen::Vector2d a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();
  };
  void AddObservedSurfaces(double t_s, const SE2& T_map_vehicle, const std::vector<SurfaceInVehicle>& surfaces,
                           bool lidar);
  // The batches due at drive time t_s given the localizer's landmark states now; with final,
  // everything not yet reported. map_revision is the map's revision the vehicle holds.
  bool Due(double t_s) const { return have_window_start_ && t_s - window_start_s_ >= options_.batch_interval_s; }
  std::vector<proto::v1::ObservationBatch> Collect(double t_s,
                                                   const std::vector<slam::LandmarkState>& states,
                                                   int64_t map_revision, bool final);
  const ObservationReportCounts& counts() const { return counts_; }

 private:
  struct Pass {
    double first_in_view_s = 0.0, last_in_view_s = 0.0;
    int num_passes = 0;
    double expected_detections = 0.0;
  };
  struct Cell {
    std::vector<int> points;             // Point landmarks (indices into map_).
    std::vector<int> occluders;          // Segments (indices into occluder_segments_).
  };
  void CheckView(double t_s, const SE2& T_map_vehicle);
  bool Occluded(const Eigen::Vector2d& from, const Eigen::Vector2d& to) const;
  bool SeenThrough(const Eigen::Vector2d& origin, const Eigen::Vector2d& target, bool lidar) const;
  void MarkSeenNear(const Eigen::Vector2d& p_m);
  std::pair<int64_t, int64_t> CellOf(const Eigen::Vector2d& p) const;
  bool AddAssociated(const slam::LandmarkState& s, int num_detections, proto::v1::ObservationBatch* b);
  Eigen::Vector2d WithoutMapPrior(const slam::LandmarkState& s);
  bool AddCandidate(const slam::LandmarkState& s, proto::v1::ObservationBatch* b);

  const ObservationReportOptions options_;
  const Projection& projection_;
  const std::vector<ViewSensor> sensors_;
  const std::function<int64_t(const std::string&)> revision_of_;

  std::vector<LocalMapLandmark> map_;
  std::map<std::string, int> map_index_of_;  // Map landmark id -> index into map_.
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> occluder_segments_;
  std::map<std::pair<int64_t, int64_t>, Cell> grid_;
  std::map<int, Pass> passes_;           // Map landmark index -> its pass in progress.
  std::set<std::string> associated_map_ids_;  // Map landmarks some state was associated to.
  std::set<int> seen_near_state_;        // Map landmark indices with a detection or state near.
  struct ObservedSurface {
    double t_s = 0.0;
    Eigen::Vector2d a_m, b_m;            // Frame m; a point has a == b.
    bool lidar = false;
  };
  std::deque<ObservedSurface> surfaces_;  // The last free_space_window_s, oldest first.
  std::set<slam::LandmarkStateId> reported_;
  std::map<slam::LandmarkStateId, int> reported_detections_;  // Associated: detections reported.

  double last_view_t_s_ = -1e300;
  double window_start_s_ = 0.0;
  bool have_window_start_ = false;
  int64_t window_index_ = 0;
  Eigen::Matrix3d pose_cov_sum_ = Eigen::Matrix3d::Zero();
  int pose_cov_count_ = 0;
  ObservationReportCounts counts_;
};

}  // namespace rl::app
