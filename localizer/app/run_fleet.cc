#include "localizer/app/run_fleet.h"

#include <chrono>

namespace rl::app {

StatusOr<std::unique_ptr<FleetLink>> FleetLink::Start(const FleetLinkOptions& options,
                                                      const io::DriveLog& log,
                                                      const Projection& projection,
                                                      const SensorSelection& sensors,
                                                      const SE2& start_in_map, std::ostream& progress) {
  std::unique_ptr<FleetLink> link(new FleetLink(options));
  HttpRunMapOptions map_options;
  map_options.tiles.base_url = options.map_url;
  map_options.tiles.cache_dir = options.map_cache_dir;
  map_options.startup_wait_s = options.startup_wait_s;
  RL_ASSIGN_OR_RETURN(link->map_, HttpRunMap::Start(map_options, projection, start_in_map, progress));
  if (!options.push) {
    progress << "run: observation upload off (--no-push)\n";
    return link;
  }

  ObservationReportOptions report;
  report.vehicle_id = options.vehicle_id;
  report.drive_id = options.drive_id.empty() ? log.info().name : options.drive_id;
  report.unix_offset_s = options.unix_offset_s;
  RL_RETURN_IF_ERROR(report.Validate());
  const HttpRunMap* map = link->map_.get();
  link->reporter_ = std::make_unique<ObservationReporter>(
      report, projection, ViewSensorsOf(log.info(), sensors.radar, sensors.lidar),
      [map](const std::string& id) { return map->RevisionOf(id); });
  link->reporter_->SetMap(link->map_->landmarks());

  client::ObservationUploaderOptions upload;
  upload.base_url = options.map_url;
  upload.queue_dir = options.queue_dir;
  upload.vehicle_token = options.vehicle_token;
  RL_ASSIGN_OR_RETURN(link->uploader_, client::ObservationUploader::Start(upload));
  link->queued_before_start_ = link->uploader_->stats().queued;
  progress << "run: pushing observations as vehicle '" << report.vehicle_id << "', drive '" << report.drive_id
           << "' (queue " << options.queue_dir;
  if (link->queued_before_start_ > 0) progress << ", " << link->queued_before_start_ << " batches from before";
  progress << ")\n";
  if (options.vehicle_token.empty()) {
    progress << "run: no vehicle token (--token or RL_VEHICLE_TOKEN): the server will refuse the "
                "batches (401); they stay queued\n";
  }
  return link;
}

void FleetLink::Enqueue(std::vector<proto::v1::ObservationBatch> batches, std::ostream& progress) {
  for (const auto& b : batches) {
    const Status s = uploader_->Enqueue(b);
    if (!s.ok()) {
      ++enqueue_failures_;
      progress << "run: observation batch " << b.batch_id() << " not queued: " << s.message() << "\n";
    }
  }
}

void FleetLink::AddObservations(const slam::ObservationBatch& batch) {
  if (!reporter_) return;
  const bool lidar = batch.source == slam::MeasurementSource::kLidar;
  if (!lidar && batch.source != slam::MeasurementSource::kRadar) return;  // Camera: lane markings.
  auto& surfaces = lidar ? pending_lidar_surfaces_ : pending_radar_surfaces_;
  for (const slam::Observation& o : batch.observations) {
    if (o.kind == ObservationKind::kPoint) {
      pending_detections_in_vehicle_.push_back(o.p0_in_vehicle);
      surfaces.push_back({o.p0_in_vehicle, o.p0_in_vehicle});
    } else {
      surfaces.push_back({o.p0_in_vehicle, o.p1_in_vehicle});
    }
  }
}

void FleetLink::OnCycle(double t_s, const std::optional<slam::GraphLocalizer::Output>& out,
                        slam::GraphLocalizer& localizer, std::ostream& progress) {
  if (out) map_->UpdatePose(t_s, out->pose.T_map_vehicle);
  if (map_->Refresh(t_s)) {
    // The graph keeps map associations by index; HttpRunMap only appends, so they stay valid.
    localizer.SetMap(map_->landmarks());
    if (reporter_) reporter_->SetMap(map_->landmarks());
    ++map_updates_;
  }
  if (!reporter_) return;
  // Detections and surfaces of the last cycle (at most one period old) placed with the pose at
  // t_s, before the pose's view check, which looks for surfaces behind the map landmarks.
  if (out) {
    reporter_->AddDetections(out->pose.T_map_vehicle, pending_detections_in_vehicle_);
    reporter_->AddObservedSurfaces(t_s, out->pose.T_map_vehicle, pending_lidar_surfaces_, /*lidar=*/true);
    reporter_->AddObservedSurfaces(t_s, out->pose.T_map_vehicle, pending_radar_surfaces_, /*lidar=*/false);
  }
  pending_detections_in_vehicle_.clear();
  pending_lidar_surfaces_.clear();
  pending_radar_surfaces_.clear();
  if (out && out->from_graph) reporter_->AddPose(t_s, out->pose.T_map_vehicle, out->pose.covariance);
  if (!reporter_->Due(t_s)) return;  // Landmarks() copies every state: only when a batch is due.
  auto due = reporter_->Collect(t_s, localizer.Landmarks(), map_->MapRevision(), /*final=*/false);
  if (!due.empty()) Enqueue(std::move(due), progress);
}

void FleetLink::Finish(double t_s, const slam::GraphLocalizer& localizer, std::ostream& progress) {
  if (!reporter_) return;
  Enqueue(reporter_->Collect(t_s, localizer.Landmarks(), map_->MapRevision(), /*final=*/true), progress);
  const auto w0 = std::chrono::steady_clock::now();
  flushed_ = uploader_->Flush(options_.flush_timeout_s);
  flush_wall_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  final_upload_ = uploader_->stats();
  const ObservationReportCounts& c = reporter_->counts();
  progress << "run: observations: " << c.batches << " batches (" << c.associated << " associated, " << c.candidates
           << " candidates, " << c.negative << " negative); upload: " << final_upload_.sent << " sent, "
           << final_upload_.duplicates << " duplicates, " << final_upload_.queued << " queued, "
           << final_upload_.rejected << " rejected";
  if (!flushed_) {
    progress << " (not drained after " << options_.flush_timeout_s << " s: " << final_upload_.last_error
             << "; the queue in " << options_.queue_dir << " is sent by the next run)";
  }
  progress << "\n";
}

json::Value FleetLink::SummaryJson() const {
  json::Value v = json::Value::MakeObject();
  const HttpRunMapStats m = map_->stats();
  json::Value map = json::Value::MakeObject();
  map["url"] = options_.map_url;
  map["cache_dir"] = options_.map_cache_dir;
  map["server_reachable_at_start"] = m.server_reachable_at_start;
  map["startup_error"] = m.startup_error.empty() ? json::Value(nullptr) : json::Value(m.startup_error);
  map["cached_tiles_at_start"] = m.cached_tiles_at_start;
  map["landmarks"] = static_cast<int64_t>(map_->landmarks().size());
  map["landmarks_added_during_run"] = m.landmarks_added_after_start;
  map["updates_in_place"] = m.updates_in_place;
  map["updates_deferred"] = m.updates_deferred;
  map["retired_kept"] = m.retired_kept;
  map["set_map_calls_during_run"] = map_updates_;
  map["revision"] = map_->MapRevision();
  map["syncs"] = m.tiles.syncs;
  map["sync_failures"] = m.tiles.failures;
  map["tile_downloads"] = m.tiles.tile_downloads;
  map["not_modified"] = m.tiles.not_modified;
  map["change_sets_applied"] = m.tiles.change_sets_applied;
  map["server_reachable_at_end"] = m.tiles.server_reachable;
  map["last_error"] = m.tiles.last_error.empty() ? json::Value(nullptr) : json::Value(m.tiles.last_error);
  v["map_service"] = map;
  json::Value up = json::Value::MakeObject();
  up["enabled"] = reporter_ != nullptr;
  if (reporter_) {
    const ObservationReportCounts& c = reporter_->counts();
    up["vehicle_id"] = options_.vehicle_id;
    up["queue_dir"] = options_.queue_dir;
    up["batches"] = c.batches;
    up["associated"] = c.associated;
    up["candidates"] = c.candidates;
    up["negative"] = c.negative;
    up["candidates_without_class"] = c.candidates_without_class;
    up["view_samples"] = c.view_samples;
    up["views_without_free_space"] = c.views_without_free_space;
    up["queued_from_earlier_runs"] = queued_before_start_;
    up["enqueue_failures"] = enqueue_failures_;
    up["sent"] = final_upload_.sent;
    up["duplicates"] = final_upload_.duplicates;
    up["queued"] = final_upload_.queued;
    up["rejected"] = final_upload_.rejected;
    up["failed_attempts"] = final_upload_.failed_attempts;
    up["drained"] = flushed_;
    up["flush_wall_s"] = flush_wall_s_;
    up["last_error"] = final_upload_.last_error.empty() ? json::Value(nullptr) : json::Value(final_upload_.last_error);
  }
  v["observation_upload"] = up;
  return v;
}

}  // namespace rl::app
