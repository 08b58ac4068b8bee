#include "mapdb/sqlite_map_store_internal.h"

#include <cstdio>

namespace rl::mapdb::internal {

using sqlite::Statement;

StatusOr<Revision> ReadRevision(sqlite::Connection* c) {
  RL_ASSIGN_OR_RETURN(Statement * s, c->Prepare("SELECT coalesce(max(revision), 0) FROM revisions"));
  RL_ASSIGN_OR_RETURN(const bool row, s->Step());
  RL_CHECK(row);
  return Revision(s->Int(0));
}

StatusOr<std::optional<GeoBox>> ReadBounds(sqlite::Connection* c) {
  RL_ASSIGN_OR_RETURN(Statement * s, c->Prepare("SELECT value FROM meta WHERE key = 'bounds'"));
  RL_ASSIGN_OR_RETURN(const bool row, s->Step());
  if (!row) return std::optional<GeoBox>();
  GeoBox b;
  const std::string text(s->Text(0));
  if (std::sscanf(text.c_str(), "%lf,%lf,%lf,%lf", &b.min_lon_deg, &b.min_lat_deg,
                  &b.max_lon_deg, &b.max_lat_deg) != 4) {
    return DataLossError("meta 'bounds' is not 4 numbers: '" + text + "'");
  }
  return std::optional<GeoBox>(b);
}

StatusOr<Revision> ReadTileRevision(sqlite::Connection* c, TileId id) {
  RL_ASSIGN_OR_RETURN(Statement * s, c->Prepare("SELECT revision FROM tiles WHERE id = ?1"));
  s->Bind(1, static_cast<int64_t>(id.value()));
  RL_ASSIGN_OR_RETURN(const bool row, s->Step());
  if (!row) return NotFoundError("tile " + std::to_string(id.value()) + " has no content");
  return Revision(s->Int(0));
}

StatusOr<std::vector<Landmark>> ReadTileLandmarks(sqlite::Connection* c, const Tiling& tiling,
                                                  sqlite::TileFrameCache* frames, TileId id) {
  RL_ASSIGN_OR_RETURN(
      Statement * s,
      c->Prepare(std::string("SELECT ") + sqlite::kLandmarkColumns +
                 " FROM landmarks WHERE master_tile = ?1 AND state = 0 ORDER BY id"));
  s->Bind(1, static_cast<int64_t>(id.value()));
  std::vector<Landmark> out;
  while (true) {
    RL_ASSIGN_OR_RETURN(const bool row, s->Step());
    if (!row) break;
    RL_ASSIGN_OR_RETURN(Landmark l, sqlite::ReadLandmarkRow(*s));
    RL_RETURN_IF_ERROR(frames->FillTileFrame(tiling, &l));
    out.push_back(std::move(l));
  }
  return out;
}

StatusOr<std::vector<BorderRef>> ReadBorderRefs(sqlite::Connection* c, TileId id) {
  RL_ASSIGN_OR_RETURN(
      Statement * s,
      c->Prepare("SELECT b.landmark_id, l.master_tile FROM border_refs b"
                 " JOIN landmarks l ON l.id = b.landmark_id WHERE b.tile = ?1"
                 " ORDER BY b.landmark_id"));
  s->Bind(1, static_cast<int64_t>(id.value()));
  std::vector<BorderRef> out;
  while (true) {
    RL_ASSIGN_OR_RETURN(const bool row, s->Step());
    if (!row) break;
    out.push_back(BorderRef{LandmarkId(s->Int(0)), TileId(static_cast<uint64_t>(s->Int(1)))});
  }
  return out;
}

}  // namespace rl::mapdb::internal
