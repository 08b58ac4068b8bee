#pragma once

#include <cstdint>
#include <functional>
#include <ostream>

namespace rl {

// A strong integer id: ids of different kinds do not convert into each other.
template <typename Tag, typename Rep = int64_t>
class StrongId {
 public:
  using rep_type = Rep;
  constexpr StrongId() = default;
  constexpr explicit StrongId(Rep value) : value_(value) {}
  constexpr Rep value() const { return value_; }
  friend constexpr bool operator==(StrongId a, StrongId b) { return a.value_ == b.value_; }
  friend constexpr bool operator!=(StrongId a, StrongId b) { return a.value_ != b.value_; }
  friend constexpr bool operator<(StrongId a, StrongId b) { return a.value_ < b.value_; }
  friend constexpr bool operator<=(StrongId a, StrongId b) { return a.value_ <= b.value_; }
  friend constexpr bool operator>(StrongId a, StrongId b) { return a.value_ > b.value_; }
  friend constexpr bool operator>=(StrongId a, StrongId b) { return a.value_ >= b.value_; }
  friend std::ostream& operator<<(std::ostream& os, StrongId id) { return os << id.value_; }

 private:
  Rep value_ = 0;
};

struct SensorIdTag {};
struct LandmarkIdTag {};
struct TileIdTag {};
struct RevisionTag {};
struct ChangeIdTag {};

using SensorId = StrongId<SensorIdTag, int32_t>;     // The `id` of a sensor in drive.json.
using LandmarkId = StrongId<LandmarkIdTag, int64_t>; // Row id of a landmark in the map store.
using TileId = StrongId<TileIdTag, uint64_t>;        // Morton-coded tile key (see mapdb/tiling.h).
using Revision = StrongId<RevisionTag, int64_t>;     // Global or per-tile map revision.
using ChangeId = StrongId<ChangeIdTag, int64_t>;     // A proposed or applied map change.

}  // namespace rl

namespace std {
template <typename Tag, typename Rep>
struct hash<rl::StrongId<Tag, Rep>> {
  size_t operator()(rl::StrongId<Tag, Rep> id) const { return std::hash<Rep>()(id.value()); }
};
}  // namespace std
