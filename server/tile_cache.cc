#include "server/tile_cache.h"

namespace rl::server {

std::shared_ptr<const std::string> TileCache::Find(TileId id, int format, Revision revision) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = index_.find(Key{id.value(), format});
  if (it == index_.end() || it->second->revision != revision) {
    ++misses_;
    return nullptr;
  }
  lru_.splice(lru_.begin(), lru_, it->second);
  ++hits_;
  return it->second->body;
}

void TileCache::Insert(TileId id, int format, Revision revision,
                       std::shared_ptr<const std::string> body) {
  const int64_t size = static_cast<int64_t>(body->size());
  if (size > max_bytes_) return;  // Larger than the whole budget: never cached.
  std::lock_guard<std::mutex> lock(mutex_);
  const Key key{id.value(), format};
  const auto it = index_.find(key);
  if (it != index_.end()) {
    // Another worker may have encoded a newer revision meanwhile: keep the newer one.
    if (it->second->revision > revision) return;
    bytes_ -= static_cast<int64_t>(it->second->body->size());
    lru_.erase(it->second);
    index_.erase(it);
  }
  lru_.push_front(Entry{key, revision, std::move(body)});
  index_[key] = lru_.begin();
  bytes_ += size;
  while (bytes_ > max_bytes_ && !lru_.empty()) {
    bytes_ -= static_cast<int64_t>(lru_.back().body->size());
    index_.erase(lru_.back().key);
    lru_.pop_back();
  }
}

TileCache::Stats TileCache::GetStats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  Stats stats;
  stats.hits = hits_;
  stats.misses = misses_;
  stats.bytes = bytes_;
  stats.entries = static_cast<int64_t>(index_.size());
  return stats;
}

}  // namespace rl::server
