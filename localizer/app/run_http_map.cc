#include "localizer/app/run_http_map.h"

#include <algorithm>
#include <cmath>

namespace rl::app {
namespace {

int64_t RevisionProperty(const MapFeature& f) {
  const json::Value* v = f.properties.Find("revision");
  if (v == nullptr || !v->is_number()) return 0;
  return static_cast<int64_t>(v->as_number());
}

bool SameGeometry(const LocalMapLandmark& a, const LocalMapLandmark& b) {
  if (a.points_m.size() != b.points_m.size() || a.landmark_class != b.landmark_class) return false;
  for (size_t i = 0; i < a.points_m.size(); ++i) {
    if ((a.points_m[i] - b.points_m[i]).norm() > 1e-6) return false;
  }
  return a.sigma_m == b.sigma_m;
}

}  // namespace

Status HttpRunMapOptions::Validate() const {
  RL_RETURN_IF_ERROR(tiles.Validate());
  if (!(startup_wait_s >= 0.0 && startup_wait_s <= 600.0)) {
    return InvalidArgumentError("map start-up wait must be in [0, 600] s");
  }
  if (!(refresh_interval_s > 0.0) || !(position_interval_s > 0.0)) {
    return InvalidArgumentError("map refresh and position intervals must be positive");
  }
  return Status::Ok();
}

StatusOr<std::unique_ptr<HttpRunMap>> HttpRunMap::Start(const HttpRunMapOptions& options,
                                                        const Projection& projection,
                                                        const SE2& start_in_map,
                                                        std::ostream& progress) {
  RL_RETURN_IF_ERROR(options.Validate());
  std::unique_ptr<HttpRunMap> map(new HttpRunMap(options, projection));
  RL_ASSIGN_OR_RETURN(map->client_, client::TileClient::Start(options.tiles));
  for (const std::string& w : map->client_->cache_warnings()) progress << "run: map cache: " << w << "\n";
  map->stats_.cached_tiles_at_start = static_cast<int64_t>(map->client_->cache().size());
  RL_ASSIGN_OR_RETURN(const LatLon start, projection.Inverse(start_in_map.translation()));
  map->client_->UpdatePosition(start, start_in_map.yaw());
  map->stats_.server_reachable_at_start = map->client_->WaitForSync(options.startup_wait_s);
  if (!map->stats_.server_reachable_at_start) {
    const client::TileClientStats s = map->client_->stats();
    map->stats_.startup_error =
        s.last_error.empty() ? "no answer within " + std::to_string(options.startup_wait_s) + " s"
                             : s.last_error;
  }
  map->Refresh(0.0, /*force=*/true);
  map->stats_.refreshes = 0;
  map->stats_.landmarks_added_after_start = 0;

  const std::string where = options.tiles.base_url;
  const std::string cache = options.tiles.cache_dir.empty() ? "memory" : options.tiles.cache_dir;
  if (map->stats_.server_reachable_at_start) {
    progress << "run: map " << where << ": " << map->landmarks_.size() << " landmarks in "
             << map->client_->cache().size() << " tiles (cache " << cache << ")\n";
  } else if (!map->landmarks_.empty()) {
    progress << "run: map server " << where << " unreachable (" << map->stats_.startup_error
             << "): localizing with the " << map->landmarks_.size() << " landmarks of "
             << map->client_->cache().size() << " cached tiles in " << cache
             << "; retrying in the background\n";
  } else {
    progress << "run: map server " << where << " unreachable (" << map->stats_.startup_error
             << ") and no cached tiles in " << cache
             << ": mapping mode until tiles arrive; retrying in the background\n";
  }
  return map;
}

void HttpRunMap::UpdatePose(double t_s, const SE2& T_map_vehicle) {
  if (t_s - last_position_t_s_ < options_.position_interval_s) return;
  const auto p = projection_.Inverse(T_map_vehicle.translation());
  if (!p.ok()) return;  // Outside the projection's domain: keep the last position.
  last_position_t_s_ = t_s;
  client_->UpdatePosition(*p, T_map_vehicle.yaw());
}

bool HttpRunMap::Refresh(double t_s, bool force) {
  if (!force && t_s - last_refresh_t_s_ < options_.refresh_interval_s) return false;
  last_refresh_t_s_ = t_s;
  if (client_->generation() == merged_generation_) return false;
  merged_generation_ = client_->generation();
  const std::shared_ptr<const LandmarkMap> cached = client_->Landmarks();
  bool changed = false;
  std::vector<bool> present(landmarks_.size(), false);
  for (const MapFeature& f : cached->features) {
    const int64_t revision = RevisionProperty(f);
    const auto known = index_of_.find(f.id);
    if (known != index_of_.end()) {
      present[known->second] = true;
      if (revision_of_[f.id] == revision) continue;  // Unchanged: no projection needed.
    }
    LandmarkMap one;
    one.features.push_back(f);
    auto local = ToLocalFrame(one, projection_);
    if (!local.ok() || local->empty()) continue;  // Outside the projection: not usable here.
    LocalMapLandmark& l = local->front();
    // Sensors read the identity the landmark had where it came from (e.g. the drive-log map's id,
    // an MRCLAM barcode), which the service keeps as its provenance source id.
    if (const json::Value* source = f.properties.Find("source_id"); source != nullptr && source->is_string()) {
      l.sensor_id = source->as_string();
    }
    revision_of_[f.id] = revision;
    if (known == index_of_.end()) {
      index_of_[f.id] = landmarks_.size();
      landmarks_.push_back(std::move(l));
      present.push_back(true);
      ++stats_.landmarks_added_after_start;
      changed = true;
    } else if (SameGeometry(landmarks_[known->second], l)) {
      // A new revision with the same geometry (e.g. properties): nothing for the localizer.
    } else if (landmarks_[known->second].points_m.size() == l.points_m.size()) {
      landmarks_[known->second] = std::move(l);
      ++stats_.updates_in_place;
      changed = true;
    } else {
      ++stats_.updates_deferred;
    }
  }
  int64_t retired = 0;
  for (const bool p : present) retired += p ? 0 : 1;
  stats_.retired_kept = retired;
  if (changed) ++stats_.refreshes;
  return changed;
}

int64_t HttpRunMap::RevisionOf(const std::string& landmark_id) const {
  const auto it = revision_of_.find(landmark_id);
  return it == revision_of_.end() ? 0 : it->second;
}

int64_t HttpRunMap::MapRevision() const {
  int64_t revision = 0;
  for (const uint64_t id : client_->cache().TileIds()) {
    client::TileCache::Entry e;
    if (client_->cache().Get(id, &e)) revision = std::max<int64_t>(revision, e.tile.revision());
  }
  return revision;
}

HttpRunMapStats HttpRunMap::stats() const {
  HttpRunMapStats s = stats_;
  s.tiles = client_->stats();
  return s;
}

}  // namespace rl::app
