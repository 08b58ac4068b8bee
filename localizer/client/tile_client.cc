#include "localizer/client/tile_client.h"

#include <chrono>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "proto/tile.pb.h"

namespace rl::client {
namespace {

constexpr double kMetresPerDegreeLat = 111320.0;
constexpr char kProtobuf[] = "application/x-protobuf";

// Moves a WGS84 position by (east, north) metres; accurate to well under a metre over the
// few hundred metres of a prefetch offset, which is all it is used for.
LatLon Offset(const LatLon& p, double east_m, double north_m) {
  const double cos_lat = std::max(0.01, std::cos(p.lat_deg * M_PI / 180.0));
  LatLon q;
  q.lat_deg = std::clamp(p.lat_deg + north_m / kMetresPerDegreeLat, -85.0, 85.0);
  q.lon_deg = p.lon_deg + east_m / (kMetresPerDegreeLat * cos_lat);
  if (q.lon_deg > 180.0) q.lon_deg -= 360.0;
  if (q.lon_deg < -180.0) q.lon_deg += 360.0;
  return q;
}

double DistanceM(const LatLon& a, const LatLon& b) {
  const double cos_lat = std::cos(0.5 * (a.lat_deg + b.lat_deg) * M_PI / 180.0);
  const double dn = (a.lat_deg - b.lat_deg) * kMetresPerDegreeLat;
  const double de = (a.lon_deg - b.lon_deg) * kMetresPerDegreeLat * cos_lat;
  return std::hypot(de, dn);
}

std::string ErrorText(const HttpResponse& r, const std::string& what) {
  std::string text = what + ": HTTP " + std::to_string(r.status);
  if (r.Header("content-type").find("json") != std::string::npos ||
      r.Header("content-type").find("text") != std::string::npos) {
    text += " " + r.body.substr(0, 200);
  }
  return text;
}

std::optional<LandmarkClass> FromProtoClass(proto::v1::LandmarkClass c) {
  const int index = static_cast<int>(c) - 1;  // The wire enum is LandmarkClass + 1.
  if (index < 0 || index >= kNumLandmarkClasses) return std::nullopt;
  return static_cast<LandmarkClass>(index);
}

}  // namespace

Status TileClientOptions::Validate() const {
  std::string host;
  int port = 0;
  RL_RETURN_IF_ERROR(ParseHttpUrl(base_url, &host, &port));
  RL_RETURN_IF_ERROR(http.Validate());
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(radius_m) || radius_m > 20000.0) {
    return InvalidArgumentError("tile client radius_m must be in (0, 20000]");
  }
  if (!std::isfinite(lookahead_m) || lookahead_m < 0.0) {
    return InvalidArgumentError("tile client lookahead_m must be >= 0");
  }
  if (!positive(resync_distance_m) || !positive(revalidate_interval_s) ||
      !positive(retry_initial_s) || !(retry_max_s >= retry_initial_s)) {
    return InvalidArgumentError("tile client intervals must be positive (retry_max >= initial)");
  }
  return Status::Ok();
}

LandmarkMap TilesToLandmarkMap(const std::vector<proto::v1::Tile>& tiles) {
  LandmarkMap map;
  std::set<int64_t> seen;
  for (const auto& tile : tiles) {
    for (const auto& l : tile.landmarks()) {
      if (l.state() != proto::v1::LANDMARK_STATE_ACTIVE || !seen.insert(l.id()).second) continue;
      const auto cls = FromProtoClass(l.landmark_class());
      if (!cls || l.geometry_wgs84_size() == 0) continue;
      MapFeature f;
      f.id = std::to_string(l.id());
      f.landmark_class = *cls;
      for (const auto& p : l.geometry_wgs84()) f.geometry.push_back({p.lat_deg(), p.lon_deg()});
      const double var = std::max(l.covariance().ee_m2(), l.covariance().nn_m2());
      if (var > 0.0 && std::isfinite(var)) f.sigma_m = std::sqrt(var);
      f.properties["source_id"] = l.provenance().source_id();
      f.properties["revision"] = json::Value(static_cast<int64_t>(l.revision()));
      f.properties["master_tile"] = std::to_string(l.master_tile());
      map.features.push_back(std::move(f));
    }
  }
  return map;
}

StatusOr<std::unique_ptr<TileClient>> TileClient::Start(const TileClientOptions& options) {
  RL_RETURN_IF_ERROR(options.Validate());
  std::unique_ptr<TileClient> client(new TileClient(options));
  RL_ASSIGN_OR_RETURN(client->cache_, TileCache::Open(options.cache_dir, &client->cache_warnings_));
  client->worker_ = std::thread([c = client.get()] { c->WorkerLoop(); });
  return client;
}

TileClient::~TileClient() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (worker_.joinable()) worker_.join();
}

void TileClient::UpdatePosition(const LatLon& position, double heading_rad) {
  if (!ValidateLatLon(position).ok() || !std::isfinite(heading_rad)) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    position_ = position;
    heading_rad_ = heading_rad;
    have_position_ = true;
    ++position_serial_;
  }
  wake_.notify_all();
}

bool TileClient::WaitForSync(double timeout_s) {
  std::unique_lock<std::mutex> lock(mutex_);
  const uint64_t target = position_serial_;
  return wake_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                        [&] { return stop_ || synced_serial_ >= target; }) &&
         !stop_ && stats_.server_reachable;
}

TileClientStats TileClient::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

std::shared_ptr<const LandmarkMap> TileClient::Landmarks() {
  const uint64_t generation = cache_->generation();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (landmarks_ && landmarks_generation_ == generation) return landmarks_;
  }
  std::vector<proto::v1::Tile> tiles;
  for (const uint64_t id : cache_->TileIds()) {
    TileCache::Entry e;
    if (cache_->Get(id, &e)) tiles.push_back(std::move(e.tile));
  }
  auto built = std::make_shared<const LandmarkMap>(TilesToLandmarkMap(tiles));
  std::lock_guard<std::mutex> lock(mutex_);
  landmarks_ = built;
  landmarks_generation_ = generation;
  return built;
}

Status TileClient::SyncTile(HttpTransport& http, uint64_t tile_id, int64_t listed_revision) {
  TileCache::Entry cached;
  const bool have = cache_->Get(tile_id, &cached);
  if (have && listed_revision >= 0 && cached.tile.revision() == listed_revision) {
    return Status::Ok();  // Up to date: no request at all.
  }
  const std::string tile_path = "/api/v1/tiles/" + std::to_string(tile_id);
  if (have && listed_revision > cached.tile.revision()) {
    // Only the difference.
    RL_ASSIGN_OR_RETURN(HttpResponse r,
                        http.Get(tile_path + "/changes?since=" +
                                 std::to_string(cached.tile.revision())));
    if (r.status == 200) {
      proto::v1::TileChanges changes;
      if (!changes.ParseFromString(r.body)) {
        return DataLossError("GET " + tile_path + "/changes: truncated or malformed Protobuf");
      }
      proto::v1::Tile updated = cached.tile;
      if (ApplyTileChanges(changes, &updated).ok()) {
        RL_RETURN_IF_ERROR(cache_->Put(updated, ""));
        std::lock_guard<std::mutex> lock(mutex_);
        ++stats_.change_sets_applied;
        return Status::Ok();
      }
    }
    // Fall through to a full download when the server cannot give the difference.
  }
  std::map<std::string, std::string> headers = {{"Accept", kProtobuf}};
  if (have && !cached.etag.empty()) headers["If-None-Match"] = cached.etag;
  RL_ASSIGN_OR_RETURN(HttpResponse r, http.Get(tile_path, headers));
  if (r.status == 304 && have) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.not_modified;
    return Status::Ok();
  }
  if (r.status != 200) return UnavailableError(ErrorText(r, "GET " + tile_path));
  proto::v1::Tile tile;
  if (!tile.ParseFromString(r.body) || tile.id() != tile_id) {
    return DataLossError("GET " + tile_path + ": truncated or malformed Protobuf tile");
  }
  RL_RETURN_IF_ERROR(cache_->Put(tile, r.Header("etag")));
  std::lock_guard<std::mutex> lock(mutex_);
  ++stats_.tile_downloads;
  return Status::Ok();
}

Status TileClient::SyncArea(const LatLon& center, double radius_m) {
  RL_RETURN_IF_ERROR(ValidateLatLon(center));
  std::lock_guard<std::mutex> sync_lock(sync_mutex_);
  RL_ASSIGN_OR_RETURN(auto http, HttpTransport::Create(options_.base_url, options_.http));
  std::ostringstream query;
  query.precision(10);
  query << "/api/v1/tiles?lat=" << center.lat_deg << "&lon=" << center.lon_deg
        << "&radius_m=" << radius_m;
  RL_ASSIGN_OR_RETURN(HttpResponse r, http->Get(query.str(), {{"Accept", kProtobuf}}));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.list_requests;
  }
  if (r.status != 200) return UnavailableError(ErrorText(r, "GET " + query.str()));
  proto::v1::TileList list;
  if (!list.ParseFromString(r.body)) {
    return DataLossError("GET " + query.str() + ": truncated or malformed Protobuf tile list");
  }
  std::set<uint64_t> listed;
  for (const auto& ref : list.tiles()) {
    listed.insert(ref.id());
    RL_RETURN_IF_ERROR(SyncTile(*http, ref.id(), ref.revision()));
  }
  // Polylines that reach into the area from outside it live in their master tiles.
  std::set<uint64_t> masters;
  for (const uint64_t id : listed) {
    TileCache::Entry e;
    if (!cache_->Get(id, &e)) continue;
    for (const auto& ref : e.tile.border_refs()) {
      if (listed.count(ref.master_tile()) == 0) masters.insert(ref.master_tile());
    }
  }
  for (const uint64_t id : masters) {
    // A master tile outside the area has no listed revision: revalidate it by ETag.
    RL_RETURN_IF_ERROR(SyncTile(*http, id, -1));
  }
  return Status::Ok();
}

void TileClient::WorkerLoop() {
  LatLon last_center;
  bool synced_once = false;
  auto last_sync = std::chrono::steady_clock::now();
  double backoff_s = 0.0;
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    const auto wait_s = backoff_s > 0.0 ? backoff_s : options_.revalidate_interval_s;
    const uint64_t seen_serial = synced_serial_;
    wake_.wait_for(lock, std::chrono::duration<double>(wait_s),
                   [&] { return stop_ || (have_position_ && position_serial_ != seen_serial &&
                                          backoff_s == 0.0); });
    if (stop_) break;
    if (!have_position_) continue;
    const LatLon p = position_;
    const uint64_t serial = position_serial_;
    const LatLon center = Offset(p, options_.lookahead_m * std::cos(heading_rad_),
                                 options_.lookahead_m * std::sin(heading_rad_));
    const double age_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - last_sync).count();
    if (synced_once && backoff_s == 0.0 && DistanceM(center, last_center) < options_.resync_distance_m &&
        age_s < options_.revalidate_interval_s) {
      synced_serial_ = serial;  // Nothing to do for this position: the area is fresh.
      wake_.notify_all();
      continue;
    }
    lock.unlock();
    const Status st = SyncArea(center, options_.radius_m);
    lock.lock();
    if (st.ok()) {
      ++stats_.syncs;
      stats_.server_reachable = true;
      backoff_s = 0.0;
      synced_once = true;
      last_center = center;
      last_sync = std::chrono::steady_clock::now();
    } else {
      ++stats_.failures;
      stats_.server_reachable = false;
      stats_.last_error = st.message();
      backoff_s = backoff_s == 0.0 ? options_.retry_initial_s
                                   : std::min(options_.retry_max_s, 2.0 * backoff_s);
    }
    synced_serial_ = serial;
    wake_.notify_all();
  }
}

}  // namespace rl::client
