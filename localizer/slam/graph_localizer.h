#pragma once

// The graph-based localizer of the paper (Sec. III-A): owns the sliding-window graph, the
// landmark states, the map index and the dead reckoning. Each Update() runs the paper's three
// steps on the measurements that arrived since the last one: local association (measurements
// -> landmark states), map association (landmark states -> map landmarks, by class on a CGAL
// index), and optimisation (Ceres), then marginalises the poses that leave the window.
//
// Inputs in time order: TwistSample (radar odometry, wheel, IMU), GnssMeasurement (projected
// into m), ObservationBatch (radar features, lidar/camera landmarks, vehicle frame). Any subset
// works. Output: the pose of the vehicle frame in m with its covariance, and the landmark
// states (SLAM-enriched map: associated to map landmarks, or new). Pure: no I/O, no clocks.

#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/landmark_map.h"
#include "common/se2.h"
#include "common/status.h"
#include "localizer/slam/association.h"
#include "localizer/slam/landmark_grid.h"
#include "localizer/slam/map_alignment.h"
#include "localizer/slam/map_consensus.h"
#include "localizer/slam/map_index.h"
#include "localizer/slam/motion_integrator.h"
#include "localizer/slam/slam_types.h"
#include "localizer/slam/sliding_window_graph.h"

namespace rl::slam {

struct GraphLocalizerOptions {
  SlidingWindowOptions window;
  MotionIntegratorOptions motion;
  AssociationOptions association;
  MapIndexOptions map_index;

  // A node is created for every Update() with new measurements, and at least this often.
  double max_node_interval_s = 1.0;

  // Observation noise where a measurement carries none: sigma = base + per_m * range.
  double radar_sigma_m = 0.25, radar_sigma_per_m = 0.005;
  double lidar_sigma_m = 0.05, lidar_sigma_per_m = 0.003;
  double camera_sigma_m = 0.08, camera_sigma_per_m = 0.03;
  // A camera measures bearing much better than range: where an observation carries no sigma,
  // a camera point gets range sigma camera_sigma_m + camera_sigma_per_m * range and this
  // bearing sigma (an ellipse along the line of sight) instead of a circle.
  double camera_bearing_sigma_rad = 0.02;
  // Model error of radar line features (paper Sec. III-C step 5), added in quadrature to the
  // fit's own sigma, which only says how well the 400 ms window's points lie on their line: the
  // same wall or road edge seen from two windows differs by ~0.5 m across and ~1.6 deg in
  // direction (median), 10-20x the fit's claim; a road edge in a turn is an arc whose chords
  // differ by more and are merged into one infinite line; and about half of the line features
  // lie on no mapped linear structure (line precision 0.37-0.47, localizer/radar/README.md).
  // Across the line (the segment's mid point): radar_line_model_sigma_m; in direction:
  // radar_line_model_sigma_rad; both in the factor (LineObservationError) and, across the
  // line, in the local association gate; the map association keeps the fit's sigma (a
  // container 2 m in front of a wall is not that wall). 2 m and 8 deg: the best of 0.5-3 m and
  // 3-10 deg on the RadarScenes drives and simulated city drives 101-105
  // (localizer/slam/README.md, "Radar line model error"); 0 and 0: the fit's sigma alone.
  double radar_line_model_sigma_m = 2.0;
  double radar_line_model_sigma_rad = 8.0 * M_PI / 180.0;
  // The radar odometry's systematic errors as a state of the graph (RelativePoseRadarBiasError):
  // the radar measures omega + k vx and vy + delta vx; 1-sigma of their zero-mean priors, 0 and
  // 0 (the default) disables the state. Self-calibration against the radar's own odometry
  // cannot see k or delta (localizer/radar/README.md, "What self-calibration cannot see"): the
  // simulator's 0.5-1.5 deg mounting errors leave |k| 0.001-0.005 rad/m (0.05-0.3 deg/s per
  // m/s: a straight road bends by up to 3 deg per 10 m) and |delta| 0.3-0.4 deg. Landmarks
  // seen along the road and the map measure both; 0.01 rad/m and 1 deg are bounds on what is
  // plausible, weak against them. Off by default: on the simulated city drives it estimates k
  // and delta to 10-25 % but does not save the radar-only runs that self-calibration loses,
  // and in mapping mode without a map it made RadarScenes seq105 drift (localizer/slam/README.md).
  double radar_yaw_rate_bias_sigma_rad_per_m = 0.0;
  double radar_side_bias_sigma_rad = 0.0;
  // Added (in quadrature) to the map's own sigma: a sensor sees a trunk's surface, a wall's
  // plaster, not the surveyed reference point.
  double map_model_sigma_m = 0.10;
  double gnss_default_sigma_m = 3.0;
  double gnss_min_sigma_m = 0.3;         // Floor on the receiver's claim.

  // Local association: floor on the relative pose uncertainty (m) and the growth of a landmark's
  // uncertainty relative to the vehicle while it is out of sight (odometry drift, m/s).
  double local_gate_floor_m = 0.1;
  double local_gate_drift_mps = 0.05;
  // Local association looks only at landmark states within this distance of a measurement
  // (on a grid of local_grid_cell_m cells); beyond it no gate of realistic width reaches.
  double local_search_radius_m = 20.0;
  double local_grid_cell_m = 10.0;

  // Map association.
  int min_observations_for_map = 2;      // More: fewer transient objects matched, later use.
  double map_search_radius_m = 5.0;      // Plus 3 sigma of the landmark's position.
  // Map association of landmark lines: the map segment must overlap the landmark's extent
  // within this margin (m), and their directions differ by at most this angle (rad).
  double map_line_extent_margin_m = 2.0;
  double map_line_max_angle_rad = 0.1;
  // Radar-first line states (no class; aggregated over many windows, they grow over several
  // structures): directions within radar_map_line_max_angle_rad, and the map segment with the
  // segments that continue it (end points within map_line_chain_m of its line: the buildings of
  // a facade, a row of containers) must cover at least radar_map_line_min_coverage of the
  // landmark's extent: a radar line that runs far beyond a short map wall and its continuation
  // is another, longer structure (a fence or parked cars beside the wall) and pulls the heading
  // toward the short wall's direction. 0: any overlap. Lidar and camera lines (classed, cm
  // precision) keep the test above: with these gates a lidar + camera drive (seed 11, 40 s)
  // went from 0.062 / 0.093 to 0.054 / 0.322 m.
  double radar_map_line_max_angle_rad = 0.05;
  double radar_map_line_min_coverage = 0.4;
  double map_line_chain_m = 0.3;
  double map_consistency_chi2 = 25.0;    // After a solve, a map prior worse than this is dropped.
  int confirm_observations = 3;          // Landmarks seen fewer times are forgotten when they leave.
  double new_landmark_min_chi2 = 25.0;   // No new landmark this close to an existing one.
  // The pairs that pass the individual gate must agree on one correction of the window with
  // the map associations made in the last map_consensus_anchor_window_s (map_consensus.h).
  // Off (the default): each pair is decided alone (gate, runner-up margin, exclusivity). Off by
  // default: on the simulated city drives it helped radar-only runs on frozen inputs (101, 102)
  // but lost city 102 with all sensors and made city 103 and the terminal truck worse
  // (localizer/slam/README.md).
  bool map_consensus_enabled = false;
  MapConsensusOptions map_consensus;
  double map_consensus_anchor_window_s = 5.0;
  // With the consensus, the individual gate uses the pose's position sigma clamped to
  // [min, max] and corrections rotating up to 3 sigma of the heading clamped to [min, max]: the
  // covariance of a radar-only window is over-confident after a few map matches (a 1 m drift
  // then fails a 0.1 m gate) and grows to tens of metres between them (every map landmark in
  // a street then passes). The consensus, not the gate, decides.
  double map_consensus_gate_min_sigma_m = 1.0;
  double map_consensus_gate_max_sigma_m = 5.0;
  double map_consensus_min_yaw_rad = 0.05;
  double map_consensus_max_yaw_rad = 0.2;

  // Initialisation (first successful one wins: initial pose, GNSS, identified landmarks, or,
  // with neither map nor GNSS, the identity = mapping in the frame of the first pose).
  std::optional<SE2> initial_pose;
  double initial_pose_sigma_m = 1.0;
  double initial_pose_sigma_yaw_rad = 0.1;
  bool expect_gnss = false;              // Wait for GNSS rather than starting at the identity.
  double init_gnss_window_s = 30.0;
  double init_gnss_min_travel_m = 15.0;  // Heading from GNSS needs this much displacement.
  int init_gnss_min_fixes = 5;
  double init_landmark_window_s = 5.0;
  // Before the vehicle has travelled enough for a GNSS heading: align the point observations
  // to the map within max(init_map_min_radius_m, 3 sigma) of the newest GNSS fix
  // (map_alignment.h). Covers the drive from its first fix, standing included. The evidence
  // grows: with a motion source the observations of the last init_map_max_window_s enter in
  // the dead-reckoning frame (cm over a few seconds), so a start where few landmarks are near
  // is aligned once the vehicle has seen enough of them; without one only the last
  // init_map_window_s (a scan or two). Observations of one landmark (within
  // init_map_merge_m in the dead-reckoning frame, same classes) enter once.
  bool init_from_map = true;
  double init_map_window_s = 0.15;
  double init_map_max_window_s = 5.0;
  double init_map_merge_m = 0.5;
  double init_map_min_radius_m = 5.0;
  double init_map_max_sigma_m = 0.3;     // Only observations this precise take part (not camera ranges).
  MapAlignmentOptions map_alignment;

  // Divergence: this many consecutive GNSS fixes (or identified observations) farther than
  // divergence_distance_m and 5 sigma from the estimate -> re-initialise.
  double divergence_distance_m = 5.0;
  int divergence_consecutive = 10;
  // GNSS multipath is not a divergence: while at least map_support_min_landmarks map-associated
  // landmark states seen in the last map_support_window_s agree with the map (chi2 below
  // map_support_chi2 after the solve) and outnumber the disagreeing ones map_support_ratio
  // to one, far GNSS fixes count only towards the much longer
  // divergence_consecutive_with_map_support (a consistent wrong association still recovers).
  int map_support_min_landmarks = 3;
  double map_support_window_s = 2.0;
  double map_support_chi2 = 9.21;
  double map_support_ratio = 2.0;        // Agreeing / disagreeing (incl. just rejected) at least.
  int divergence_consecutive_with_map_support = 150;  // 30 s of 5 Hz fixes.
  double identified_outlier_distance_m = 1.5;

  // Keep a MapAssociationEvent for every map association and rejection (diagnosis; memory grows
  // with the drive, a few hundred events per minute of radar).
  bool record_map_events = false;

  Status Validate() const;
};

// One map association decision, for diagnosis: when a landmark state was tied to a map landmark
// (or its prior dropped), with the geometry in m and the pose estimate of the node at that time.
struct MapAssociationEvent {
  enum class Kind { kAssociated, kRejectedInconsistent };
  Kind kind = Kind::kAssociated;
  Timestamp t;
  LandmarkStateId state = 0;
  ObservationKind state_kind = ObservationKind::kPoint;
  std::string map_id;
  double chi2 = 0.0;                    // Gate chi2 (associated) or prior chi2 (rejected).
  int num_observations = 0;
  Segment2 state_in_map;                // Point: a == b; line: the extent's end points.
  Segment2 map_geometry;                // Point: a == b; line: the map segment.
  SE2 T_map_node;                       // The newest node's estimate at that time.
};

struct GraphLocalizerSummary {
  std::string initialised_by = "none";   // "initial_pose", "gnss", "landmark_ids", "map", "identity".
  std::optional<Timestamp> initialised_at;
  int updates = 0;
  int nodes = 0;
  int solves = 0;
  int solver_iterations = 0;
  int marginalised_poses = 0;
  int reinitialisations = 0;
  int gnss_far_fixes_map_supported = 0;  // Far from the estimate while the map agreed (multipath).
  int observations = 0;                  // Given.
  int observations_associated = 0;       // To an existing landmark state.
  int observations_new_landmark = 0;
  int observations_ambiguous = 0;
  int observations_dropped = 0;          // Near but outside the gate, or before initialisation.
  int identified_outliers = 0;
  int gnss_fixes = 0;
  int map_associations = 0;
  int map_ambiguous = 0;
  int map_rejected_inconsistent = 0;
  // Updates whose candidate pairs found no consensus (map_consensus.h), by reason.
  int map_consensus_too_few = 0;
  int map_consensus_ambiguous = 0;
  int landmarks_forgotten = 0;
  // Map alignment before initialisation (map_alignment.h): attempts and why each ended.
  int init_map_attempts = 0;
  std::map<std::string, int> init_map_outcomes;  // MapAlignmentOutcomeName -> count.
  int init_map_best_inliers = 0;                 // Most distinct map landmarks any attempt explained.
  // Estimated radar errors k (rad/m) and delta (rad) (radar_yaw_rate_bias_sigma_rad_per_m), last values.
  std::optional<double> radar_yaw_rate_bias_rad_per_m;
  std::optional<double> radar_side_bias_rad;
};

class GraphLocalizer {
 public:
  explicit GraphLocalizer(const GraphLocalizerOptions& options);
  // Fails on invalid options.
  static StatusOr<std::unique_ptr<GraphLocalizer>> Create(const GraphLocalizerOptions& options);

  // The prior map in frame m (empty: mapping mode).
  void SetMap(std::vector<LocalMapLandmark> map);

  void AddTwist(const TwistSample& s);
  void AddGnss(const GnssMeasurement& g);
  void AddObservations(const ObservationBatch& batch);

  // Runs the graph on what arrived up to t. Returns the pose at t (nullopt before
  // initialisation). `from_graph` tells a new optimised node from a dead-reckoned prediction.
  struct Output {
    PoseWithCovariance pose;
    bool from_graph = false;
  };
  std::optional<Output> Update(Timestamp t);

  bool initialised() const { return initialised_; }
  const GraphLocalizerSummary& summary() const { return summary_; }
  // Landmark states seen at least confirm_observations times (or map-associated).
  std::vector<LandmarkState> Landmarks() const;
  const MapIndex* map() const { return map_.get(); }
  // Empty unless options.record_map_events.
  const std::vector<MapAssociationEvent>& map_events() const { return map_events_; }

 private:
  struct PendingGnss {
    GnssMeasurement g;
  };
  struct IdentifiedSighting {
    Timestamp t;
    std::string id;
    Eigen::Vector2d p_in_vehicle;
  };

  bool TryInitialize(Timestamp t);
  void StartAt(Timestamp t, const SE2& T_map_vehicle, const Eigen::Matrix3d& covariance, const std::string& how);
  std::optional<SE2> AlignGnss(Timestamp t, double* sigma_m, double* sigma_yaw) const;
  std::optional<SE2> AlignGnssSince(Timestamp t, Timestamp since, std::optional<double> yaw_hint, double* sigma_m,
                                    double* sigma_yaw) const;
  // The pose and its 1-sigma position (m) and heading (rad) uncertainty.
  std::optional<SE2> AlignToMapNearGnss(Timestamp t, double* sigma_m, double* sigma_yaw_rad);
  std::optional<SE2> AlignIdentified(Timestamp t,
                                     Timestamp since = Timestamp(-std::numeric_limits<double>::infinity())) const;
  NodeId CreateNode(Timestamp t);
  void AttachGnss(NodeId node, const SE2& T_map_node);
  void AttachObservations(NodeId node, const SE2& T_map_node, const Eigen::Matrix3d& pose_cov);
  void AssociateToMap(Timestamp t, const Eigen::Matrix3d& pose_cov);
  void CheckMapConsistency(Timestamp t);
  void RecordMapEvent(MapAssociationEvent::Kind kind, Timestamp t, const LandmarkState& s, const MapCandidate& c,
                      double chi2);
  // Whether the map backs the estimate at t (rejected_now: map priors dropped in this update).
  bool MapSupports(Timestamp t, int rejected_now) const;
  void RefreshLandmarkStates();
  void OnLandmarksLeft(const std::vector<LandmarkStateId>& ids);
  void Reactivate(LandmarkState& s);
  void Reinitialize(Timestamp t);
  void SetMapPriorFor(const LandmarkState& s, const MapCandidate& c);
  double ObservationSigma(MeasurementSource src, const Observation& o) const;
  std::vector<LandmarkClass> MapClassesFor(const LandmarkState& s) const;
  void UpdateGrid(const LandmarkState& s);
  void EraseLandmark(LandmarkStateId id);
  LandmarkStateId NewLandmark(const Observation& o, MeasurementSource src, Timestamp t,
                              const Eigen::Vector2d& p0_map, const Eigen::Vector2d& p1_map);

  GraphLocalizerOptions options_;
  GraphLocalizerSummary summary_;
  MotionIntegrator motion_;
  SlidingWindowGraph graph_;
  std::unique_ptr<MapIndex> map_;
  std::map<LandmarkStateId, LandmarkState> landmarks_;
  LandmarkGrid point_grid_, line_grid_;            // Over landmarks_, for local association.
  std::map<std::string, LandmarkStateId> by_sensor_id_;
  std::set<std::pair<LandmarkStateId, int>> map_blacklist_;
  std::map<int, LandmarkStateId> map_holder_;     // Map landmark index -> landmark state.
  std::map<LandmarkStateId, MapCandidate> map_match_;  // Landmark state -> map landmark (segment).
  std::map<LandmarkStateId, double> info_sum_;    // Isotropic information of each state (1/m^2).
  LandmarkStateId next_landmark_ = 1;
  std::vector<MapAssociationEvent> map_events_;

  std::vector<GnssMeasurement> pending_gnss_;
  std::vector<ObservationBatch> pending_batches_;
  std::deque<GnssMeasurement> gnss_history_;      // For (re-)initialisation.
  std::deque<IdentifiedSighting> id_history_;
  std::deque<ObservationBatch> init_batches_;    // Before initialisation, for AlignToMapNearGnss.
  bool init_batches_fresh_ = false;
  // The evidence of the last alignment attempt: a new attempt needs a new fix or more of it.
  std::optional<Timestamp> init_map_last_fix_t_;
  size_t init_map_last_observations_ = 0;

  bool initialised_ = false;
  Eigen::Matrix3d newest_covariance_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d last_motion_covariance_ = Eigen::Matrix3d::Zero();
  Timestamp far_since_;
  int gnss_far_count_ = 0;              // Consecutive far fixes without map support.
  int gnss_far_supported_count_ = 0;    // Consecutive far fixes, map support or not.
  int id_far_count_ = 0;
  std::optional<Timestamp> last_node_t_;
};

}  // namespace rl::slam
