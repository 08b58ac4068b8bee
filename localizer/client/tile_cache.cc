#include "localizer/client/tile_cache.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

namespace rl::client {
namespace {

// On-disk record: "RLTILE1\n" <etag length> "\n" <etag> <serialized Tile>.
constexpr char kMagic[] = "RLTILE1\n";

}  // namespace

Status ApplyTileChanges(const proto::v1::TileChanges& changes, proto::v1::Tile* tile) {
  if (changes.tile_id() != tile->id()) {
    return InvalidArgumentError("changes for tile " + std::to_string(changes.tile_id()) +
                                " applied to tile " + std::to_string(tile->id()));
  }
  if (changes.since_revision() != tile->revision()) {
    return FailedPreconditionError(
        "changes since revision " + std::to_string(changes.since_revision()) +
        " applied to tile " + std::to_string(tile->id()) + " at revision " +
        std::to_string(tile->revision()));
  }
  std::map<int64_t, proto::v1::Landmark> by_id;
  for (const auto& l : tile->landmarks()) by_id[l.id()] = l;
  for (const int64_t id : changes.removed_ids()) by_id.erase(id);
  for (const auto& l : changes.changed()) by_id[l.id()] = l;
  for (const auto& l : changes.added()) by_id[l.id()] = l;
  tile->clear_landmarks();
  for (auto& [id, l] : by_id) *tile->add_landmarks() = std::move(l);
  tile->mutable_border_refs()->CopyFrom(changes.border_refs());
  tile->set_revision(changes.to_revision());
  return Status::Ok();
}

StatusOr<std::unique_ptr<TileCache>> TileCache::Open(const std::string& folder,
                                                     std::vector<std::string>* warnings) {
  std::unique_ptr<TileCache> cache(new TileCache(folder));
  if (folder.empty()) return cache;
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) return UnavailableError("tile cache folder '" + folder + "': " + ec.message());
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    const auto path = entry.path();
    if (path.extension() != ".tile") {
      if (path.extension() == ".tmp") std::filesystem::remove(path, ec);  // Interrupted write.
      continue;
    }
    std::ifstream in(path, std::ios::binary);
    std::stringstream buf;
    buf << in.rdbuf();
    const std::string data = buf.str();
    const size_t magic_len = std::strlen(kMagic);
    bool ok = data.compare(0, magic_len, kMagic) == 0;
    Entry e;
    if (ok) {
      const size_t nl = data.find('\n', magic_len);
      ok = nl != std::string::npos;
      if (ok) {
        size_t etag_len = 0;
        try {
          etag_len = std::stoul(data.substr(magic_len, nl - magic_len));
        } catch (...) {
          ok = false;
        }
        ok = ok && nl + 1 + etag_len <= data.size();
        if (ok) {
          e.etag = data.substr(nl + 1, etag_len);
          ok = e.tile.ParseFromArray(data.data() + nl + 1 + etag_len,
                                     static_cast<int>(data.size() - nl - 1 - etag_len));
        }
      }
    }
    if (!ok || path.stem().string() != std::to_string(e.tile.id())) {
      if (warnings != nullptr) warnings->push_back("dropped corrupt cached tile " + path.string());
      std::filesystem::remove(path, ec);
      continue;
    }
    const uint64_t id = e.tile.id();
    cache->entries_[id] = std::move(e);
  }
  return cache;
}

std::string TileCache::PathFor(uint64_t tile_id) const {
  return (std::filesystem::path(folder_) / (std::to_string(tile_id) + ".tile")).string();
}

Status TileCache::Put(const proto::v1::Tile& tile, const std::string& etag) {
  if (!folder_.empty()) {
    std::string data = kMagic;
    data += std::to_string(etag.size()) + "\n" + etag;
    if (!tile.AppendToString(&data)) return InternalError("cannot serialize tile");
    const std::string path = PathFor(tile.id());
    const std::string tmp = path + "." + std::to_string(::getpid()) + ".tmp";
    {
      std::FILE* f = std::fopen(tmp.c_str(), "wb");
      if (f == nullptr) return UnavailableError("cannot write '" + tmp + "': " + std::strerror(errno));
      const bool written = std::fwrite(data.data(), 1, data.size(), f) == data.size();
      const bool flushed = std::fflush(f) == 0 && ::fsync(fileno(f)) == 0;
      std::fclose(f);
      if (!written || !flushed) {
        std::remove(tmp.c_str());
        return UnavailableError("cannot write '" + tmp + "' (disk full?)");
      }
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
      std::remove(tmp.c_str());
      return UnavailableError("cannot rename '" + tmp + "': " + std::strerror(errno));
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  entries_[tile.id()] = Entry{tile, etag};
  ++generation_;
  return Status::Ok();
}

bool TileCache::Get(uint64_t tile_id, Entry* out) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = entries_.find(tile_id);
  if (it == entries_.end()) return false;
  *out = it->second;
  return true;
}

std::vector<uint64_t> TileCache::TileIds() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<uint64_t> ids;
  for (const auto& [id, e] : entries_) ids.push_back(id);
  return ids;
}

size_t TileCache::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return entries_.size();
}

uint64_t TileCache::generation() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return generation_;
}

}  // namespace rl::client
