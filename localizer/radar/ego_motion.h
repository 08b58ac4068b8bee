#pragma once

// Instantaneous ego-motion of the vehicle from the Doppler velocities of one window of scans of
// several radars: Steps 1, 2 and 3a of the paper's Sec. III-B (after Kellner et al., ICRA 2014,
// and Kellner 2016, PhD). Step 4a (outliers against the previous cycles, prediction) and the
// fixed-rate cycle are in ego_motion_tracker.h; Step 3b (calibration) in calibration.h.
//
// Frames and units: motion = (omega_radps, vx_mps, vy_mps) of the vehicle frame (rear axle,
// x forward, y left) expressed in the vehicle frame, at the common time T_odo. Detections are in
// their sensor frames (azimuth CCW from boresight, Doppler negative when approaching).

#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "common/drive_data.h"
#include "common/ids.h"
#include "common/status.h"
#include "common/time.h"
#include "localizer/radar/msac.h"
#include "localizer/radar/odr.h"

namespace rl::radar {

// One radar as the odometry models it: the mounting (beta_j, x_j, y_j), the scale factors
// alpha_vD and alpha_thetaS of Eq. (odo_overall) and the measurement noise (from drive.json).
struct RadarSensor {
  SensorId id;
  double x_m = 0.0;                 // x_j in the vehicle frame.
  double y_m = 0.0;                 // y_j.
  double yaw_rad = 0.0;             // beta_j, boresight yaw in the vehicle frame.
  double alpha_doppler = 1.0;       // alpha_{j,vD}: scale of the measured Doppler.
  double alpha_azimuth = 1.0;       // alpha_{j,thetaS}: scale of the measured azimuth.
  double sigma_doppler_mps = 0.03;  // sigma_vD of the manufacturer (drive.json).
  double sigma_azimuth_rad = 0.0087;  // sigma_thetaS.
  // Added to the radar's scan stamps to put them on the vehicle (reference) clock: the latency
  // of the radar's time stamps, a calibration parameter (Step 3b against a reference). 0 = the
  // stamps are taken as they are.
  double time_offset_s = 0.0;
};

// The radars of drive.json with their nominal mounting; sigmas absent there get the defaults
// above. Sensors of other types are left out.
std::vector<RadarSensor> RadarSensorsFromDrive(const DriveInfo& drive);

// The motion around T_odo extrapolated from the last cycles (constant acceleration): the rates
// and headings that Step 1 needs for time sync, the reference of the gate and the v_y that
// Step 2 subtracts.
struct MotionPrior {
  Timestamp t_ref;
  Eigen::Vector3d motion = Eigen::Vector3d::Zero();  // (omega, vx, vy) at t_ref.
  Eigen::Vector3d rate = Eigen::Vector3d::Zero();    // d/dt of motion (rad/s^2, m/s^2, m/s^2).
  double age_s = 0.0;  // Time from the last accepted result to t_ref (widens the gate).
  // Noise scale (Step 2) of the last accepted cycles whose scale was not limited, 0 when
  // unknown: the reference of max_noise_scale_change and the scale of the re-selection around a
  // prediction, since a window whose majority moves cannot measure its own scatter.
  double noise_scale = 0.0;

  Eigen::Vector3d MotionAt(Timestamp t) const { return motion + rate * (t - t_ref); }
  // psi(to) - psi(from): the integral of the extrapolated yaw rate.
  double HeadingChange(Timestamp from, Timestamp to) const {
    const double a = from - t_ref, b = to - t_ref;
    return motion[0] * (b - a) + 0.5 * rate[0] * (b * b - a * a);
  }
};

struct EgoMotionOptions {
  // Step 1.
  bool time_sync = true;            // Synchronise each scan T_j to T_odo (needs a prior).
  // Step 2, first stage: gate against the prior with a simple vehicle model. The largest change
  // of the motion the vehicle can make in the time since the last accepted result, plus a
  // margin for the prior's own error; wider gates keep more movers, narrower ones lose the
  // static world after a manoeuvre the model does not foresee.
  bool gating = true;
  double max_longitudinal_accel_mps2 = 8.0;   // Emergency braking of a car (~0.8 g).
  double max_lateral_accel_mps2 = 4.0;        // Change rate of v_y (side slip).
  double max_yaw_accel_radps2 = 2.0;
  double gate_margin_mps = 0.5;               // Velocity margin of the prior (m/s).
  double gate_margin_radps = 0.1;             // Yaw-rate margin of the prior.
  double gate_sigmas = 3.0;                   // Plus this many measurement sigmas.
  // Step 2, second stage: MSAC on the 2D plane (omega, vx) after subtracting v_y of the prior.
  // A detection is an inlier when |residual| <= msac_threshold_sigmas * sigma_i with
  // sigma_i^2 = (alpha_vD sigma_vD)^2 + (df/dtheta * alpha_thetaS sigma_thetaS)^2, the residual's
  // standard deviation from the sensor's sigma_vD and sigma_thetaS. For Gaussian noise a
  // threshold of k sigmas keeps erf(k/sqrt(2)) of the static detections: 1.04 keeps 70 %, the
  // middle of the paper's 60-80 % (0.84 -> 60 %, 1.28 -> 80 %).
  double msac_threshold_sigmas = 1.04;
  // Real radars scatter more than their datasheet says (RadarScenes: 1-3x, multipath, azimuth
  // worse at the edges). With this on, sigma_i is multiplied by the noise scale s measured in the
  // window (1.4826 * median |r_i| / sigma_i under a first, wide MSAC consensus), so that the
  // threshold keeps the intended share of the static detections on any drive without tuning.
  bool estimate_noise_scale = true;
  // The scale per radar instead of one for the window (radars of one car scatter differently:
  // RadarScenes' front radars 1.3-1.7x wider than its side radars), so that each radar's
  // detections are weighted by their own scatter in the ODR; a radar with fewer than
  // min_detections_for_sensor_scale detections in the window takes the window's scale.
  bool per_sensor_noise_scale = false;
  int min_detections_for_sensor_scale = 20;
  // The measured scale may differ from the last accepted cycles' (MotionPrior::noise_scale) by
  // at most this factor: a radar's scatter does not jump between cycles, a window whose
  // majority moves does (its median residual is the movers', 15-35x on the terminal drive).
  double max_noise_scale_change = 2.0;
  double consensus_threshold_sigmas = 3.0;  // The first, wide MSAC pass (times the nominal sigma).
  MsacOptions msac;
  bool refine_inliers = true;       // Re-select the inliers with the ODR solution and refit,
  int max_refine_passes = 8;        // until the set is stable or this many passes.
  // Band of that re-selection around the solution, in measured sigmas; 0 = the MSAC band.
  // The consensus band above decides which detections are static; the re-selected band is the
  // sample of the fit. A band of +-k sigma re-centred on its own solution is a skipped mean
  // (Huber 1981, Sec. 4.2) with the variance factor 1 / (P - 2 k phi(k)) over least squares
  // (P = erf(k / sqrt 2)): 4.6 at 1.04 sigma (70 %), 1.36 at 2, 1.11 at 2.5, 1.03 at 3. Wider
  // bands take more of the static detections' tails (a std 1/sqrt(factor) lower) and also more
  // of the movers near the static curve and of the multipath: on the real drives (RadarScenes)
  // 2 sigma lowers the yaw-rate scatter, 3 sigma biases it (README, Measured figures).
  double refine_threshold_sigmas = 2.0;
  int min_detections = 10;          // Fewer in the window (after the gate): kTooFewDetections.
  int min_inliers = 8;              // Fewer consensus detections: kTooFewInliers.
  double min_inlier_ratio = 0.15;   // Also kTooFewInliers below this share of the detections.
  // Step 3a. The ODR stops at a relative change of 1e-7 (1 um/s at 10 m/s, far below the
  // noise); OdrOptions' default 1e-10 (scipy.odr's precision, for the reference test) costs
  // iterations that do not change the result here.
  OdrOptions odr = [] {
    OdrOptions o;
    o.relative_tolerance = 1e-7;
    return o;
  }();

  Status Validate() const;
};

struct EgoMotion {
  enum class Termination { kConverged, kTooFewDetections, kTooFewInliers, kNotConverged,
                           kPredicted };
  Termination termination = Termination::kTooFewDetections;
  Timestamp t;                                        // T_odo.
  Eigen::Vector3d motion = Eigen::Vector3d::Zero();   // (yaw_rate_radps, vx_mps, vy_mps)
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  int num_detections = 0;   // In the window.
  int num_gated = 0;        // Left after the gate (Step 2, first stage).
  int num_inliers = 0;      // Used in the ODR.
  int num_sensors = 0;      // Radars with at least one inlier.
  double noise_scale = 1.0; // Measured scatter over the sensors' nominal sigmas (Step 2).
  bool noise_scale_limited = false;  // The measured scale was outside max_noise_scale_change.
  bool ok() const { return termination == Termination::kConverged; }
};
const char* TerminationName(EgoMotion::Termination t);

// One scan of the window with its radar's model.
struct ScanInput {
  const RadarSensor* sensor = nullptr;
  const RadarScan* scan = nullptr;
};

// A detection that the ODR used: scan `scan_index` of the window, detection `detection_index`.
struct InlierRef {
  int scan_index = 0;
  int detection_index = 0;
};

// Reusable buffers of EstimateEgoMotion (the window's equations, the MSAC rows, the ODR's
// arrays), owned by the caller that runs cycle after cycle: allocating and freeing these
// (100-200 kB with 6 x 200 detections) every cycle made glibc hand the memory back to the kernel
// and fault it in again, a third of the cycle's time. Scratch only: a copy starts empty.
class EgoMotionWorkspace {
 public:
  EgoMotionWorkspace();
  ~EgoMotionWorkspace();
  EgoMotionWorkspace(const EgoMotionWorkspace&);
  EgoMotionWorkspace& operator=(const EgoMotionWorkspace&);
  EgoMotionWorkspace(EgoMotionWorkspace&&) noexcept;
  EgoMotionWorkspace& operator=(EgoMotionWorkspace&&) noexcept;
  struct Buffers;
  Buffers& buffers() { return *buffers_; }

 private:
  std::unique_ptr<Buffers> buffers_;
};

// Steps 1-3a on one window. `prior` is nullptr on the first cycle (then neither time sync nor
// gating, and v_y = 0 in Step 2). `inliers` (optional) receives the detections used.
// `workspace` (optional) lends the buffers.
EgoMotion EstimateEgoMotion(const std::vector<ScanInput>& window, Timestamp t_odo,
                            const MotionPrior* prior, const EgoMotionOptions& options,
                            std::vector<InlierRef>* inliers = nullptr,
                            EgoMotionWorkspace* workspace = nullptr);

// Steps 1, 2 (gate) and 3a with the consensus of Step 2 replaced by the detections within the
// inlier band around `hypothesis` (Step 4a's prediction at t_odo): when the majority of a window
// moves (a tractor-trailer crossing in front of a stopped truck), the static minority that
// agrees with the prediction still measures the ego-motion. Same terminations and result.
EgoMotion EstimateEgoMotionAround(const std::vector<ScanInput>& window, Timestamp t_odo,
                                  const MotionPrior& prior, const Eigen::Vector3d& hypothesis,
                                  const EgoMotionOptions& options,
                                  std::vector<InlierRef>* inliers = nullptr,
                                  EgoMotionWorkspace* workspace = nullptr);

// The naive baseline: RANSAC (inlier count, fixed threshold) on the full 3-parameter system and
// ordinary least squares on the inliers; no time sync, no gate, no ODR, nominal mounting.
struct NaiveEgoMotionOptions {
  double threshold_mps = 0.2;       // |residual| of an inlier.
  MsacOptions ransac;
  int min_inliers = 8;
  Status Validate() const;
};
EgoMotion EstimateEgoMotionNaive(const std::vector<ScanInput>& window, Timestamp t_odo,
                                 const NaiveEgoMotionOptions& options,
                                 std::vector<InlierRef>* inliers = nullptr);

}  // namespace rl::radar
