#pragma once

// The vehicle's link to the map service during `localizer run --map http://HOST:PORT`: the map
// tiles (HttpRunMap: prefetch along the heading, disk cache, ETag, /changes) feeding the graph
// localizer, and the observation batches (ObservationReporter) pushed through the on-disk queue
// of an ObservationUploader. Everything network-bound runs on the clients' worker threads; a
// localization cycle only touches memory (and, once per batch, writes a batch file).

#include <memory>
#include <optional>
#include <ostream>
#include <string>

#include "common/json.h"
#include "common/status.h"
#include "localizer/app/run_http_map.h"
#include "localizer/app/run_inputs.h"
#include "localizer/app/run_observations.h"
#include "localizer/client/observation_uploader.h"
#include "localizer/io/drive_log.h"
#include "localizer/slam/graph_localizer.h"

namespace rl::app {

struct FleetLinkOptions {
  std::string map_url;        // "http://HOST:PORT".
  std::string map_cache_dir;  // Tile cache (kept across runs).
  bool push = true;           // Upload observation batches.
  std::string queue_dir;      // On-disk upload queue (kept across runs: unsent batches survive).
  std::string vehicle_id = "vehicle";
  std::string drive_id;       // Default: the drive's name.
  std::string vehicle_token;  // Bearer token of role vehicle (mapserver --tokens).
  double startup_wait_s = 10.0;   // First tile sync before the first cycle.
  double flush_timeout_s = 10.0;  // At the end: wait at most this long for the queue to drain.
  double unix_offset_s = 0.0;     // Unix time of drive time 0.
};

class FleetLink {
 public:
  static StatusOr<std::unique_ptr<FleetLink>> Start(const FleetLinkOptions& options,
                                                    const io::DriveLog& log,
                                                    const Projection& projection,
                                                    const SensorSelection& sensors,
                                                    const SE2& start_in_map, std::ostream& progress);

  // The map landmarks (frame m, stable indices) for GraphLocalizer::SetMap.
  const std::vector<LocalMapLandmark>& map() const { return map_->landmarks(); }

  // One localization cycle at drive time t_s, after Update(): follows the vehicle with the tile
  // client, hands changed tiles to the localizer (SetMap), feeds the reporter and queues the
  // batches that are due. Never waits for the network.
  void OnCycle(double t_s, const std::optional<slam::GraphLocalizer::Output>& out,
               slam::GraphLocalizer& localizer, std::ostream& progress);
  // The observations handed to the localizer since the last cycle (their point detections
  // tell the reporter which map landmarks were seen).
  void AddObservations(const slam::ObservationBatch& batch);
  // End of the drive: the last batch, then a bounded wait for the queue to drain. Prints the
  // upload counts.
  void Finish(double t_s, const slam::GraphLocalizer& localizer, std::ostream& progress);

  // Map and upload figures for run_summary.json.
  json::Value SummaryJson() const;

 private:
  explicit FleetLink(FleetLinkOptions options) : options_(std::move(options)) {}
  void Enqueue(std::vector<proto::v1::ObservationBatch> batches, std::ostream& progress);

  const FleetLinkOptions options_;
  std::unique_ptr<HttpRunMap> map_;
  std::unique_ptr<ObservationReporter> reporter_;
  std::unique_ptr<client::ObservationUploader> uploader_;
  std::vector<Eigen::Vector2d> pending_detections_in_vehicle_;
  std::vector<ObservationReporter::SurfaceInVehicle> pending_lidar_surfaces_, pending_radar_surfaces_;
  int64_t enqueue_failures_ = 0;
  int64_t map_updates_ = 0;
  bool flushed_ = false;
  double flush_wall_s_ = 0.0;
  client::ObservationUploaderStats final_upload_;
  int64_t queued_before_start_ = 0;
};

}  // namespace rl::app
