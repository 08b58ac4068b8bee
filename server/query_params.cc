#include "server/query_params.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <vector>

namespace rl::server {
namespace {

constexpr double kEarthMeanRadiusM = 6371008.8;  // IUGG mean radius of the WGS84 ellipsoid.
constexpr double kDegToRad = M_PI / 180.0;

std::string Quote(std::string_view text) {
  constexpr size_t kMaxShown = 64;  // Error bodies stay small even for hostile input.
  std::string shown(text.substr(0, kMaxShown));
  if (text.size() > kMaxShown) shown += "...";
  return "'" + shown + "'";
}

Status NotANumber(std::string_view text, std::string_view name, const char* what) {
  return InvalidArgumentError(std::string(name) + ": " + Quote(text) + " is not " + what);
}

}  // namespace

StatusOr<double> ParseFiniteDouble(std::string_view text, std::string_view name) {
  if (text.empty()) return InvalidArgumentError(std::string(name) + ": empty value");
  // from_chars does not take a leading '+'; accept it as people write it.
  std::string_view digits = text;
  if (digits.front() == '+') digits.remove_prefix(1);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (ec == std::errc::result_out_of_range) {
    return InvalidArgumentError(std::string(name) + ": " + Quote(text) + " is out of range");
  }
  if (ec != std::errc() || end != digits.data() + digits.size()) {
    return NotANumber(text, name, "a number");
  }
  if (!std::isfinite(value)) {
    return InvalidArgumentError(std::string(name) + ": " + Quote(text) +
                                " is not a finite number");
  }
  return value;
}

StatusOr<int64_t> ParseInt64(std::string_view text, std::string_view name) {
  if (text.empty()) return InvalidArgumentError(std::string(name) + ": empty value");
  int64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec == std::errc::result_out_of_range) {
    return InvalidArgumentError(std::string(name) + ": " + Quote(text) + " is out of range");
  }
  if (ec != std::errc() || end != text.data() + text.size()) {
    return NotANumber(text, name, "an integer");
  }
  return value;
}

StatusOr<uint64_t> ParseUint64(std::string_view text, std::string_view name) {
  if (text.empty()) return InvalidArgumentError(std::string(name) + ": empty value");
  uint64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec == std::errc::result_out_of_range) {
    return InvalidArgumentError(std::string(name) + ": " + Quote(text) + " is out of range");
  }
  if (ec != std::errc() || end != text.data() + text.size()) {
    return NotANumber(text, name, "a non-negative integer");
  }
  return value;
}

StatusOr<mapdb::GeoBox> ParseBbox(std::string_view text, std::string_view name) {
  std::vector<std::string_view> parts;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    parts.push_back(text.substr(start, comma == std::string_view::npos ? comma : comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
    if (parts.size() > 4) break;
  }
  if (parts.size() != 4) {
    return InvalidArgumentError(std::string(name) + ": " + Quote(text) +
                                " must be four numbers minlon,minlat,maxlon,maxlat");
  }
  const char* const kFields[4] = {"minlon", "minlat", "maxlon", "maxlat"};
  double v[4];
  for (int i = 0; i < 4; ++i) {
    RL_ASSIGN_OR_RETURN(v[i], ParseFiniteDouble(parts[i], std::string(name) + "." + kFields[i]));
  }
  mapdb::GeoBox box{v[0], v[1], v[2], v[3]};
  for (int i : {0, 2}) {
    if (v[i] < -180.0 || v[i] > 180.0) {
      return InvalidArgumentError(std::string(name) + "." + kFields[i] + ": " +
                                  Quote(parts[i]) + " is outside [-180, 180]");
    }
  }
  for (int i : {1, 3}) {
    if (v[i] < -90.0 || v[i] > 90.0) {
      return InvalidArgumentError(std::string(name) + "." + kFields[i] + ": " +
                                  Quote(parts[i]) + " is outside [-90, 90]");
    }
  }
  if (box.min_lon_deg > box.max_lon_deg) {
    return InvalidArgumentError(std::string(name) +
                                ": minlon > maxlon (boxes across the antimeridian are not "
                                "supported; split the box in two)");
  }
  if (box.min_lat_deg > box.max_lat_deg) {
    return InvalidArgumentError(std::string(name) + ": minlat > maxlat");
  }
  return box;
}

double BoxAreaKm2(const mapdb::GeoBox& box) {
  const double mid_lat_rad = 0.5 * (box.min_lat_deg + box.max_lat_deg) * kDegToRad;
  const double height_m = (box.max_lat_deg - box.min_lat_deg) * kDegToRad * kEarthMeanRadiusM;
  const double width_m =
      (box.max_lon_deg - box.min_lon_deg) * kDegToRad * kEarthMeanRadiusM * std::cos(mid_lat_rad);
  return height_m * width_m * 1e-6;
}

StatusOr<std::string> RequireQuery(const Request& request, std::string_view name) {
  const std::string* value = request.Query(name);
  if (value == nullptr) {
    return InvalidArgumentError("missing query parameter '" + std::string(name) + "'");
  }
  return *value;
}

Status CheckQueryKeys(const Request& request, std::initializer_list<std::string_view> allowed) {
  for (size_t i = 0; i < request.query.size(); ++i) {
    const std::string& key = request.query[i].first;
    for (size_t j = 0; j < i; ++j) {
      if (request.query[j].first == key) {
        return InvalidArgumentError("query parameter " + Quote(key) + " is given more than once");
      }
    }
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    std::string list;
    for (std::string_view a : allowed) {
      if (!list.empty()) list += ", ";
      list += a;
    }
    return InvalidArgumentError("unknown query parameter " + Quote(key) +
                                "; this endpoint takes " + (list.empty() ? "none" : list));
  }
  return Status::Ok();
}

}  // namespace rl::server
