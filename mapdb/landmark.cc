#include "mapdb/landmark.h"

#include <cmath>
#include <cstring>

namespace rl::mapdb {
namespace {

// FNV-1a over the bytes of the content fields (little-endian hosts: an int64 or a double is
// hashed as its 8 bytes in memory order, low byte first). The fixed-size fields take the
// unrolled 8-byte step; the values are those of the plain byte loop (tested against pinned
// hashes: stored content_hash columns must stay valid).
class Hasher {
 public:
  static constexpr uint64_t kPrime = 1099511628211ULL;
  void Bytes(const void* data, size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    uint64_t h = h_;
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
      uint64_t w;
      std::memcpy(&w, p + i, sizeof(w));
      h = Word(h, w);
    }
    for (; i < n; ++i) h = (h ^ p[i]) * kPrime;
    h_ = h;
  }
  void Double(double d) {
    if (d == 0.0) d = 0.0;  // -0 and +0 hash alike.
    uint64_t w;
    std::memcpy(&w, &d, sizeof(w));
    h_ = Word(h_, w);
  }
  void Int(int64_t v) { h_ = Word(h_, static_cast<uint64_t>(v)); }
  void String(const std::string& s) {
    Int(static_cast<int64_t>(s.size()));
    Bytes(s.data(), s.size());
  }
  uint64_t value() const { return h_; }

 private:
  // Eight FNV-1a byte steps over the bytes of w, low byte first.
  static uint64_t Word(uint64_t h, uint64_t w) {
    h = (h ^ (w & 0xff)) * kPrime;
    h = (h ^ ((w >> 8) & 0xff)) * kPrime;
    h = (h ^ ((w >> 16) & 0xff)) * kPrime;
    h = (h ^ ((w >> 24) & 0xff)) * kPrime;
    h = (h ^ ((w >> 32) & 0xff)) * kPrime;
    h = (h ^ ((w >> 40) & 0xff)) * kPrime;
    h = (h ^ ((w >> 48) & 0xff)) * kPrime;
    h = (h ^ (w >> 56)) * kPrime;
    return h;
  }

  uint64_t h_ = 14695981039346656037ULL;
};

static_assert(sizeof(double) == sizeof(uint64_t), "the hash layout needs 64-bit doubles");
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "Hasher::Word hashes the low byte first");

// "landmark '<source id>'": built only for an error message.
std::string Where(const Landmark& landmark) {
  return "landmark '" + landmark.provenance.source_id + "'";
}

bool LatLonValid(const LatLon& p) {
  return std::isfinite(p.lat_deg) && std::isfinite(p.lon_deg) && std::abs(p.lat_deg) <= 90.0 &&
         std::abs(p.lon_deg) <= 180.0;
}

}  // namespace

const char* LandmarkStateName(LandmarkState s) {
  switch (s) {
    case LandmarkState::kActive: return "active";
    case LandmarkState::kProposed: return "proposed";
    case LandmarkState::kRetired: return "retired";
  }
  return "unknown";
}

const char* LandmarkSourceName(LandmarkSource s) {
  switch (s) {
    case LandmarkSource::kImport: return "import";
    case LandmarkSource::kFleet: return "fleet";
  }
  return "unknown";
}

// The checks run on every write, so nothing is allocated unless one fails (the message is
// built then).
Status ValidateLandmark(const Landmark& landmark) {
  const std::string& sid = landmark.provenance.source_id;
  if (sid.empty()) return InvalidArgumentError("landmark without provenance.source_id");
  const size_t n = landmark.geometry_wgs84.size();
  if (IsLinearClass(landmark.landmark_class)) {
    if (n < 2) {
      return InvalidArgumentError(Where(landmark) + ": geometry of class " +
                                  std::string(LandmarkClassName(landmark.landmark_class)) +
                                  " needs >= 2 vertices, has " + std::to_string(n));
    }
  } else if (n != 1) {
    return InvalidArgumentError(Where(landmark) + ": geometry of class " +
                                std::string(LandmarkClassName(landmark.landmark_class)) +
                                " needs exactly 1 point, has " + std::to_string(n));
  }
  for (size_t i = 0; i < n; ++i) {
    if (LatLonValid(landmark.geometry_wgs84[i])) continue;
    return ValidateLatLon(landmark.geometry_wgs84[i])
        .WithContext(Where(landmark) + ": geometry vertex " + std::to_string(i));
  }
  if (n >= 2) {
    bool distinct = false;
    for (size_t i = 1; i < n && !distinct; ++i) {
      distinct = landmark.geometry_wgs84[i].lat_deg != landmark.geometry_wgs84[0].lat_deg ||
                 landmark.geometry_wgs84[i].lon_deg != landmark.geometry_wgs84[0].lon_deg;
    }
    if (!distinct) return InvalidArgumentError(Where(landmark) + ": polyline has no length");
  }
  const Eigen::Matrix2d& c = landmark.covariance_en_m2;
  if (!c.allFinite()) return InvalidArgumentError(Where(landmark) + ": covariance is not finite");
  if (std::abs(c(0, 1) - c(1, 0)) > 1e-9 * (1.0 + std::abs(c(0, 1)))) {
    return InvalidArgumentError(Where(landmark) + ": covariance is not symmetric");
  }
  if (c(0, 0) < 0.0 || c(1, 1) < 0.0 || c(0, 0) * c(1, 1) - c(0, 1) * c(1, 0) < -1e-12) {
    return InvalidArgumentError(Where(landmark) + ": covariance is not positive semi-definite");
  }
  if (landmark.evidence.observation_count < 0) {
    return InvalidArgumentError(Where(landmark) + ": evidence.observation_count is negative");
  }
  if (landmark.properties_json.empty() || landmark.properties_json.front() != '{') {
    return InvalidArgumentError(Where(landmark) + ": properties_json is not a JSON object");
  }
  return Status::Ok();
}

uint64_t ContentHash(const Landmark& l) {
  Hasher h;
  h.Int(static_cast<int64_t>(l.landmark_class));
  h.Int(static_cast<int64_t>(l.geometry_wgs84.size()));
  for (const LatLon& p : l.geometry_wgs84) {
    h.Double(p.lat_deg);
    h.Double(p.lon_deg);
  }
  h.Double(l.covariance_en_m2(0, 0));
  h.Double(l.covariance_en_m2(0, 1));
  h.Double(l.covariance_en_m2(1, 1));
  h.Int(static_cast<int64_t>(l.provenance.source));
  h.String(l.provenance.source_id);
  h.Int(static_cast<int64_t>(l.provenance.drive_ids.size()));
  for (const std::string& d : l.provenance.drive_ids) h.String(d);
  h.Int(l.evidence.observation_count);
  h.Double(l.evidence.first_seen.seconds);
  h.Double(l.evidence.last_seen.seconds);
  h.Int(static_cast<int64_t>(l.state));
  h.String(l.properties_json);
  return h.value();
}

Eigen::Matrix2d IsotropicCovariance(double sigma_m) {
  return Eigen::Matrix2d::Identity() * (sigma_m * sigma_m);
}

}  // namespace rl::mapdb
