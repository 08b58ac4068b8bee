#include "mapdb/sqlite_landmark_row.h"

#include <cstring>

namespace rl::mapdb::sqlite {

const char* const kLandmarkColumns =
    "id, source_id, class, state, master_tile, revision, geometry, cov_ee_m2, cov_en_m2, "
    "cov_nn_m2, source, dataset, drive_ids, observation_count, first_seen_unix_s, "
    "last_seen_unix_s, properties";
const char* const kLandmarkColumnsAliased =
    "l.id, l.source_id, l.class, l.state, l.master_tile, l.revision, l.geometry, l.cov_ee_m2, "
    "l.cov_en_m2, l.cov_nn_m2, l.source, l.dataset, l.drive_ids, l.observation_count, "
    "l.first_seen_unix_s, l.last_seen_unix_s, l.properties";

std::string EncodeGeometry(const std::vector<LatLon>& geometry) {
  static_assert(sizeof(double) == 8, "float64 expected");
  std::string blob(geometry.size() * 16, '\0');
  for (size_t i = 0; i < geometry.size(); ++i) {
    std::memcpy(&blob[i * 16], &geometry[i].lat_deg, 8);  // Little-endian hosts only (x86, ARM).
    std::memcpy(&blob[i * 16 + 8], &geometry[i].lon_deg, 8);
  }
  return blob;
}

StatusOr<std::vector<LatLon>> DecodeGeometry(std::string_view blob) {
  if (blob.empty() || blob.size() % 16 != 0) {
    return DataLossError("geometry blob of " + std::to_string(blob.size()) +
                         " bytes is not a list of (lat, lon) float64 pairs");
  }
  std::vector<LatLon> out(blob.size() / 16);
  for (size_t i = 0; i < out.size(); ++i) {
    std::memcpy(&out[i].lat_deg, blob.data() + i * 16, 8);
    std::memcpy(&out[i].lon_deg, blob.data() + i * 16 + 8, 8);
  }
  return out;
}

StatusOr<Landmark> ReadLandmarkRow(const Statement& s, int f) {
  Landmark l;
  l.id = LandmarkId(s.Int(f + 0));
  const std::string where = "landmarks row " + std::to_string(l.id.value());
  l.provenance.source_id = std::string(s.Text(f + 1));
  const int64_t cls = s.Int(f + 2);
  if (cls < 0 || cls >= kNumLandmarkClasses) return DataLossError(where + ": bad class");
  l.landmark_class = static_cast<LandmarkClass>(cls);
  const int64_t state = s.Int(f + 3);
  if (state < 0 || state > 2) return DataLossError(where + ": bad state");
  l.state = static_cast<LandmarkState>(state);
  l.master_tile = TileId(static_cast<uint64_t>(s.Int(f + 4)));
  l.revision = Revision(s.Int(f + 5));
  StatusOr<std::vector<LatLon>> g = DecodeGeometry(s.Blob(f + 6));
  if (!g.ok()) return g.status().WithContext(where);
  l.geometry_wgs84 = std::move(g).value();
  l.covariance_en_m2 << s.Double(f + 7), s.Double(f + 8), s.Double(f + 8), s.Double(f + 9);
  const int64_t source = s.Int(f + 10);
  if (source < 0 || source > 1) return DataLossError(where + ": bad source");
  l.provenance.source = static_cast<LandmarkSource>(source);
  l.provenance.dataset = std::string(s.Text(f + 11));
  const std::string_view drives = s.Text(f + 12);
  size_t pos = 0;
  while (pos < drives.size()) {
    size_t end = drives.find('\n', pos);
    if (end == std::string_view::npos) end = drives.size();
    l.provenance.drive_ids.emplace_back(drives.substr(pos, end - pos));
    pos = end + 1;
  }
  l.evidence.observation_count = s.Int(f + 13);
  l.evidence.first_seen = UnixTime{s.Double(f + 14)};
  l.evidence.last_seen = UnixTime{s.Double(f + 15)};
  l.properties_json = std::string(s.Text(f + 16));
  return l;
}

Status TileFrameCache::FillTileFrame(const Tiling& tiling, Landmark* landmark) {
  RL_ASSIGN_OR_RETURN(const TileCoord coord, Tiling::Decode(landmark->master_tile));
  const uint64_t key = (static_cast<uint64_t>(coord.level) << 32) | coord.x;
  auto it = columns_.find(key);
  if (it == columns_.end()) {
    if (columns_.size() >= max_columns_) columns_.clear();
    const LatLon centre = tiling.Center(landmark->master_tile);
    Column column;
    RL_ASSIGN_OR_RETURN(column.projection,
                        Projection::LocalTransverseMercator(LatLon{0.0, centre.lon_deg}));
    it = columns_.emplace(key, std::move(column)).first;
  }
  Column& column = it->second;
  auto origin = column.origin_by_row.find(coord.y);
  if (origin == column.origin_by_row.end()) {
    RL_ASSIGN_OR_RETURN(const Eigen::Vector2d o,
                        column.projection->Forward(tiling.Center(landmark->master_tile)));
    origin = column.origin_by_row.emplace(coord.y, o).first;
  }
  landmark->geometry_in_tile_m.clear();
  landmark->geometry_in_tile_m.reserve(landmark->geometry_wgs84.size());
  for (const LatLon& p : landmark->geometry_wgs84) {
    RL_ASSIGN_OR_RETURN(const Eigen::Vector2d en, column.projection->Forward(p));
    landmark->geometry_in_tile_m.push_back(en - origin->second);
  }
  return Status::Ok();
}

}  // namespace rl::mapdb::sqlite
