#pragma once

#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

#include "common/ids.h"

namespace rl::server {

// Encoded tile bodies keyed by (tile id, format), each tagged with the tile revision it was
// encoded at. A hit needs the caller to know the current revision (one indexed lookup), so the
// cache never serves a stale tile, even while another process writes the map; what it saves is
// reading the landmarks and encoding them. Least recently used entries go first once the bodies
// exceed the byte budget. Thread-safe (one mutex held for a hash lookup and a list splice).
class TileCache {
 public:
  explicit TileCache(int64_t max_bytes) : max_bytes_(max_bytes) {}

  // The body encoded at exactly `revision`, or nullptr.
  std::shared_ptr<const std::string> Find(TileId id, int format, Revision revision);
  void Insert(TileId id, int format, Revision revision, std::shared_ptr<const std::string> body);

  struct Stats {
    uint64_t hits = 0;
    uint64_t misses = 0;
    int64_t bytes = 0;
    int64_t entries = 0;
  };
  Stats GetStats() const;

 private:
  struct Key {
    uint64_t tile;
    int format;
    bool operator==(const Key& o) const { return tile == o.tile && format == o.format; }
  };
  struct KeyHash {
    size_t operator()(const Key& k) const { return std::hash<uint64_t>()(k.tile * 4 + k.format); }
  };
  struct Entry {
    Key key;
    Revision revision;
    std::shared_ptr<const std::string> body;
  };

  const int64_t max_bytes_;
  mutable std::mutex mutex_;
  std::list<Entry> lru_;  // Front: most recently used.
  std::unordered_map<Key, std::list<Entry>::iterator, KeyHash> index_;
  int64_t bytes_ = 0;
  uint64_t hits_ = 0;
  uint64_t misses_ = 0;
};

}  // namespace rl::server
