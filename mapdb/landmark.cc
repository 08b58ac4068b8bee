#include "mapdb/landmark.h"

#include <cmath>
#include <cstring>

namespace rl::mapdb {
namespace {

// FNV-1a over the bytes of the content fields.
class Hasher {
 public:
  void Bytes(const void* data, size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) {
      h_ ^= p[i];
      h_ *= 1099511628211ULL;
    }
  }
  void Double(double d) {
    if (d == 0.0) d = 0.0;  // -0 and +0 hash alike.
    Bytes(&d, sizeof(d));
  }
  void Int(int64_t v) { Bytes(&v, sizeof(v)); }
  void String(const std::string& s) {
    Int(static_cast<int64_t>(s.size()));
    Bytes(s.data(), s.size());
  }
  uint64_t value() const { return h_; }

 private:
  uint64_t h_ = 14695981039346656037ULL;
};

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

Status ValidateLandmark(const Landmark& landmark) {
  const std::string& sid = landmark.provenance.source_id;
  const std::string where = "landmark '" + sid + "'";
  if (sid.empty()) return InvalidArgumentError("landmark without provenance.source_id");
  const size_t n = landmark.geometry_wgs84.size();
  if (IsLinearClass(landmark.landmark_class)) {
    if (n < 2) {
      return InvalidArgumentError(where + ": geometry of class " +
                                  std::string(LandmarkClassName(landmark.landmark_class)) +
                                  " needs >= 2 vertices, has " + std::to_string(n));
    }
  } else if (n != 1) {
    return InvalidArgumentError(where + ": geometry of class " +
                                std::string(LandmarkClassName(landmark.landmark_class)) +
                                " needs exactly 1 point, has " + std::to_string(n));
  }
  for (size_t i = 0; i < n; ++i) {
    RL_RETURN_IF_ERROR(ValidateLatLon(landmark.geometry_wgs84[i])
                           .WithContext(where + ": geometry vertex " + std::to_string(i)));
  }
  if (n >= 2) {
    bool distinct = false;
    for (size_t i = 1; i < n && !distinct; ++i) {
      distinct = landmark.geometry_wgs84[i].lat_deg != landmark.geometry_wgs84[0].lat_deg ||
                 landmark.geometry_wgs84[i].lon_deg != landmark.geometry_wgs84[0].lon_deg;
    }
    if (!distinct) return InvalidArgumentError(where + ": polyline has no length");
  }
  const Eigen::Matrix2d& c = landmark.covariance_en_m2;
  if (!c.allFinite()) return InvalidArgumentError(where + ": covariance is not finite");
  if (std::abs(c(0, 1) - c(1, 0)) > 1e-9 * (1.0 + std::abs(c(0, 1)))) {
    return InvalidArgumentError(where + ": covariance is not symmetric");
  }
  if (c(0, 0) < 0.0 || c(1, 1) < 0.0 || c(0, 0) * c(1, 1) - c(0, 1) * c(1, 0) < -1e-12) {
    return InvalidArgumentError(where + ": covariance is not positive semi-definite");
  }
  if (landmark.evidence.observation_count < 0) {
    return InvalidArgumentError(where + ": evidence.observation_count is negative");
  }
  if (landmark.properties_json.empty() || landmark.properties_json.front() != '{') {
    return InvalidArgumentError(where + ": properties_json is not a JSON object");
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
