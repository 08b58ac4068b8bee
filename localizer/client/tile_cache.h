#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "common/status.h"
#include "proto/tile.pb.h"

namespace rl::client {

// Applies what changed in a tile (GET /api/v1/tiles/{id}/changes?since=REV) to the tile as it
// was at since_revision: drop removed ids, replace changed, insert added (kept ordered by id),
// take the new complete border_refs, and move to to_revision. The result equals the tile the
// server serves at to_revision.
Status ApplyTileChanges(const proto::v1::TileChanges& changes, proto::v1::Tile* tile);

// The vehicle's tile cache: every tile it has, in memory and (when a folder is given) on disk,
// one `<tile id>.tile` file per tile with its ETag, written atomically (temporary file +
// rename), so a crash leaves either the old or the new tile, and a restart starts from the
// tiles it had. Thread-safe.
class TileCache {
 public:
  struct Entry {
    proto::v1::Tile tile;
    std::string etag;          // As the server sent it; empty when unknown.
  };

  // Loads what `folder` holds (empty: memory only). Corrupt files are skipped and reported in
  // `warnings` (and removed), never fatal.
  static StatusOr<std::unique_ptr<TileCache>> Open(const std::string& folder,
                                                   std::vector<std::string>* warnings);

  // Stores or replaces a tile. The disk write happens before the memory update.
  Status Put(const proto::v1::Tile& tile, const std::string& etag);
  bool Get(uint64_t tile_id, Entry* out) const;
  std::vector<uint64_t> TileIds() const;
  size_t size() const;
  // Increases on every Put: readers can tell when the landmark set changed.
  uint64_t generation() const;

 private:
  explicit TileCache(std::string folder) : folder_(std::move(folder)) {}
  std::string PathFor(uint64_t tile_id) const;

  const std::string folder_;
  mutable std::mutex mutex_;
  std::map<uint64_t, Entry> entries_;
  uint64_t generation_ = 0;
};

}  // namespace rl::client
