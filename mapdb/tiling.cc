#include "mapdb/tiling.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

namespace rl::mapdb {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kEquatorM = 40075016.68557849;  // WGS84 equatorial circumference.
constexpr double kEarthRadiusM = 6371008.8;      // Mean radius for the circle test.

uint64_t Spread(uint32_t v) {
  uint64_t x = v;
  x = (x | (x << 16)) & 0x0000FFFF0000FFFFULL;
  x = (x | (x << 8)) & 0x00FF00FF00FF00FFULL;
  x = (x | (x << 4)) & 0x0F0F0F0F0F0F0F0FULL;
  x = (x | (x << 2)) & 0x3333333333333333ULL;
  x = (x | (x << 1)) & 0x5555555555555555ULL;
  return x;
}

uint32_t Compact(uint64_t x) {
  x &= 0x5555555555555555ULL;
  x = (x | (x >> 1)) & 0x3333333333333333ULL;
  x = (x | (x >> 2)) & 0x0F0F0F0F0F0F0F0FULL;
  x = (x | (x >> 4)) & 0x00FF00FF00FF00FFULL;
  x = (x | (x >> 8)) & 0x0000FFFF0000FFFFULL;
  x = (x | (x >> 16)) & 0x00000000FFFFFFFFULL;
  return static_cast<uint32_t>(x);
}

double Radians(double deg) { return deg * kPi / 180.0; }

double HaversineM(const LatLon& a, const LatLon& b) {
  const double dlat = Radians(b.lat_deg - a.lat_deg);
  const double dlon = Radians(b.lon_deg - a.lon_deg);
  const double s = std::sin(dlat / 2) * std::sin(dlat / 2) +
                   std::cos(Radians(a.lat_deg)) * std::cos(Radians(b.lat_deg)) *
                       std::sin(dlon / 2) * std::sin(dlon / 2);
  return 2.0 * kEarthRadiusM * std::asin(std::min(1.0, std::sqrt(s)));
}

}  // namespace

Status GeoBox::Validate(const std::string& what) const {
  for (double v : {min_lon_deg, min_lat_deg, max_lon_deg, max_lat_deg}) {
    if (!std::isfinite(v)) return InvalidArgumentError(what + ": coordinate is not a finite number");
  }
  if (std::abs(min_lat_deg) > 90.0 || std::abs(max_lat_deg) > 90.0) {
    return OutOfRangeError(what + ": latitude outside [-90, 90]");
  }
  if (std::abs(min_lon_deg) > 180.0 || std::abs(max_lon_deg) > 180.0) {
    return OutOfRangeError(what + ": longitude outside [-180, 180]");
  }
  if (min_lon_deg > max_lon_deg || min_lat_deg > max_lat_deg) {
    return InvalidArgumentError(what + ": min is greater than max (expected minlon,minlat,maxlon,maxlat)");
  }
  return Status::Ok();
}

bool GeoBox::Contains(const LatLon& p) const {
  return p.lon_deg >= min_lon_deg && p.lon_deg <= max_lon_deg && p.lat_deg >= min_lat_deg &&
         p.lat_deg <= max_lat_deg;
}

bool GeoBox::Intersects(const GeoBox& o) const {
  return min_lon_deg <= o.max_lon_deg && o.min_lon_deg <= max_lon_deg &&
         min_lat_deg <= o.max_lat_deg && o.min_lat_deg <= max_lat_deg;
}

void GeoBox::Extend(const LatLon& p) {
  min_lon_deg = std::min(min_lon_deg, p.lon_deg);
  max_lon_deg = std::max(max_lon_deg, p.lon_deg);
  min_lat_deg = std::min(min_lat_deg, p.lat_deg);
  max_lat_deg = std::max(max_lat_deg, p.lat_deg);
}

GeoBox GeoBox::Empty() { return GeoBox{1e300, 1e300, -1e300, -1e300}; }

StatusOr<GeoBox> ParseGeoBox(const std::string& text) {
  double v[4];
  size_t pos = 0;
  for (int i = 0; i < 4; ++i) {
    const size_t end = i < 3 ? text.find(',', pos) : text.size();
    if (end == std::string::npos) {
      return InvalidArgumentError("bbox '" + text + "': expected 4 numbers minlon,minlat,maxlon,maxlat");
    }
    const std::string part = text.substr(pos, end - pos);
    char* stop = nullptr;
    v[i] = std::strtod(part.c_str(), &stop);
    if (part.empty() || stop == part.c_str() || *stop != '\0') {
      return InvalidArgumentError("bbox '" + text + "': '" + part + "' is not a number");
    }
    pos = end + 1;
  }
  if (text.find(',', pos > text.size() ? text.size() : pos) != std::string::npos) {
    return InvalidArgumentError("bbox '" + text + "': expected exactly 4 numbers");
  }
  GeoBox box{v[0], v[1], v[2], v[3]};
  RL_RETURN_IF_ERROR(box.Validate("bbox '" + text + "'"));
  return box;
}

uint64_t MortonEncode(uint32_t x, uint32_t y) { return Spread(x) | (Spread(y) << 1); }

void MortonDecode(uint64_t code, uint32_t* x, uint32_t* y) {
  *x = Compact(code);
  *y = Compact(code >> 1);
}

Tiling::Tiling(int level) : level_(level) {
  RL_CHECK(level >= kMinLevel && level <= kMaxLevel);
}

StatusOr<Tiling> Tiling::Create(int level) {
  if (level < kMinLevel || level > kMaxLevel) {
    return OutOfRangeError("tile level " + std::to_string(level) + " outside " +
                           std::to_string(kMinLevel) + ".." + std::to_string(kMaxLevel));
  }
  return Tiling(level);
}

void Tiling::ToTileXY(const LatLon& p, double* tx, double* ty) const {
  const double n = std::ldexp(1.0, level_);
  const double lat = Radians(p.lat_deg);
  *tx = (p.lon_deg + 180.0) / 360.0 * n;
  *ty = (1.0 - std::log(std::tan(lat) + 1.0 / std::cos(lat)) / kPi) / 2.0 * n;
}

StatusOr<TileId> Tiling::TileFor(const LatLon& p) const {
  RL_RETURN_IF_ERROR(ValidateLatLon(p));
  if (std::abs(p.lat_deg) >= kMaxLatDeg) {
    return OutOfRangeError("latitude " + std::to_string(p.lat_deg) +
                           " outside the Web Mercator tiling (|lat| < 85.0511)");
  }
  double tx = 0.0, ty = 0.0;
  ToTileXY(p, &tx, &ty);
  const uint32_t max_index = (1u << level_) - 1u;
  const uint32_t x = static_cast<uint32_t>(std::clamp(std::floor(tx), 0.0, double(max_index)));
  const uint32_t y = static_cast<uint32_t>(std::clamp(std::floor(ty), 0.0, double(max_index)));
  return Encode(x, y);
}

TileId Tiling::Encode(uint32_t x, uint32_t y) const {
  return TileId((uint64_t{1} << (2 * level_)) | MortonEncode(x, y));
}

StatusOr<TileCoord> Tiling::Decode(TileId id) {
  const uint64_t v = id.value();
  if (v == 0) return InvalidArgumentError("tile id 0 is not a tile");
  int top = 63;
  while (((v >> top) & 1u) == 0) --top;
  if (top % 2 != 0 || top / 2 > kMaxLevel) {
    return InvalidArgumentError("tile id " + std::to_string(v) + " is malformed");
  }
  TileCoord c;
  c.level = top / 2;
  MortonDecode(v & ~(uint64_t{1} << top), &c.x, &c.y);
  return c;
}

Status Tiling::CheckTileId(TileId id) const {
  RL_ASSIGN_OR_RETURN(const TileCoord c, Decode(id));
  if (c.level != level_) {
    return InvalidArgumentError("tile id " + std::to_string(id.value()) + " is of level " +
                                std::to_string(c.level) + ", this map uses level " +
                                std::to_string(level_));
  }
  return Status::Ok();
}

GeoBox Tiling::Bounds(TileId id) const {
  const StatusOr<TileCoord> c = Decode(id);
  RL_CHECK(c.ok());
  const double n = std::ldexp(1.0, c->level);
  auto lon = [n](double x) { return x / n * 360.0 - 180.0; };
  auto lat = [n](double y) { return std::atan(std::sinh(kPi * (1.0 - 2.0 * y / n))) * 180.0 / kPi; };
  return GeoBox{lon(c->x), lat(c->y + 1.0), lon(c->x + 1.0), lat(c->y)};
}

LatLon Tiling::Center(TileId id) const {
  const StatusOr<TileCoord> c = Decode(id);
  RL_CHECK(c.ok());
  const double n = std::ldexp(1.0, c->level);
  const double y = c->y + 0.5;
  return LatLon{std::atan(std::sinh(kPi * (1.0 - 2.0 * y / n))) * 180.0 / kPi,
                (c->x + 0.5) / n * 360.0 - 180.0};
}

double Tiling::TileSizeMetersAt(double lat_deg) const {
  return kEquatorM * std::cos(Radians(lat_deg)) / std::ldexp(1.0, level_);
}

std::string Tiling::FrameDefinition(TileId id) const {
  return LocalTransverseMercatorDefinition(Center(id));
}

std::vector<TileId> Tiling::Neighbours(TileId id) const {
  const StatusOr<TileCoord> c = Decode(id);
  RL_CHECK(c.ok());
  const int64_t n = int64_t{1} << c->level;
  std::vector<TileId> out;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      if (dx == 0 && dy == 0) continue;
      const int64_t y = int64_t{c->y} + dy;
      if (y < 0 || y >= n) continue;
      const int64_t x = ((int64_t{c->x} + dx) % n + n) % n;
      out.push_back(TileId((uint64_t{1} << (2 * c->level)) |
                           MortonEncode(static_cast<uint32_t>(x), static_cast<uint32_t>(y))));
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

StatusOr<std::vector<TileId>> Tiling::TilesCovering(const GeoBox& box, size_t max_tiles) const {
  RL_RETURN_IF_ERROR(box.Validate());
  const double lat_limit = kMaxLatDeg - 1e-9;
  const LatLon nw{std::min(box.max_lat_deg, lat_limit), box.min_lon_deg};
  const LatLon se{std::max(box.min_lat_deg, -lat_limit), box.max_lon_deg};
  RL_ASSIGN_OR_RETURN(const TileId a, TileFor(nw));
  RL_ASSIGN_OR_RETURN(const TileId b, TileFor(se));
  const TileCoord ca = Decode(a).value();
  const TileCoord cb = Decode(b).value();
  const uint64_t count = uint64_t{cb.x - ca.x + 1} * uint64_t{cb.y - ca.y + 1};
  if (count > max_tiles) {
    return ResourceExhaustedError("area too large: it needs " + std::to_string(count) +
                                  " tiles, at most " + std::to_string(max_tiles) + " allowed");
  }
  std::vector<TileId> out;
  out.reserve(count);
  for (uint32_t y = ca.y; y <= cb.y; ++y) {
    for (uint32_t x = ca.x; x <= cb.x; ++x) out.push_back(Encode(x, y));
  }
  std::sort(out.begin(), out.end());
  return out;
}

StatusOr<std::vector<TileId>> Tiling::TilesCoveringCircle(const LatLon& centre, double radius_m,
                                                          size_t max_tiles) const {
  RL_RETURN_IF_ERROR(ValidateLatLon(centre).WithContext("circle centre"));
  if (!std::isfinite(radius_m) || radius_m < 0.0) {
    return InvalidArgumentError("radius_m must be a finite number >= 0");
  }
  if (radius_m > 1e6) return OutOfRangeError("radius_m above 1000 km");
  const double dlat_deg = radius_m / kEarthRadiusM * 180.0 / kPi;
  const double coslat = std::max(std::cos(Radians(centre.lat_deg)), 1e-6);
  const double dlon_deg = std::min(180.0, dlat_deg / coslat);
  const GeoBox box{std::max(-180.0, centre.lon_deg - dlon_deg),
                   std::max(-90.0, centre.lat_deg - dlat_deg),
                   std::min(180.0, centre.lon_deg + dlon_deg),
                   std::min(90.0, centre.lat_deg + dlat_deg)};
  RL_ASSIGN_OR_RETURN(std::vector<TileId> candidates, TilesCovering(box, max_tiles));
  std::vector<TileId> out;
  for (TileId id : candidates) {
    const GeoBox b = Bounds(id);
    const LatLon nearest{std::clamp(centre.lat_deg, b.min_lat_deg, b.max_lat_deg),
                         std::clamp(centre.lon_deg, b.min_lon_deg, b.max_lon_deg)};
    if (HaversineM(centre, nearest) <= radius_m) out.push_back(id);
  }
  return out;
}

LatLon Tiling::Anchor(const std::vector<LatLon>& g) {
  RL_CHECK(!g.empty());
  if (g.size() == 1) return g[0];
  // Half the length, measured in degrees scaled by cos(lat): a planar approximation that is
  // deterministic and good enough to pick a tile.
  const double coslat = std::cos(Radians(g[0].lat_deg));
  std::vector<double> cumulative(g.size(), 0.0);
  for (size_t i = 1; i < g.size(); ++i) {
    const double dx = (g[i].lon_deg - g[i - 1].lon_deg) * coslat;
    const double dy = g[i].lat_deg - g[i - 1].lat_deg;
    cumulative[i] = cumulative[i - 1] + std::hypot(dx, dy);
  }
  const double half = cumulative.back() / 2.0;
  for (size_t i = 1; i < g.size(); ++i) {
    if (cumulative[i] >= half) {
      const double seg = cumulative[i] - cumulative[i - 1];
      const double t = seg > 0.0 ? (half - cumulative[i - 1]) / seg : 0.0;
      return LatLon{g[i - 1].lat_deg + t * (g[i].lat_deg - g[i - 1].lat_deg),
                    g[i - 1].lon_deg + t * (g[i].lon_deg - g[i - 1].lon_deg)};
    }
  }
  return g.back();
}

StatusOr<TileId> Tiling::MasterTile(const std::vector<LatLon>& geometry) const {
  if (geometry.empty()) return InvalidArgumentError("empty geometry has no master tile");
  return TileFor(Anchor(geometry));
}

StatusOr<std::vector<TileId>> Tiling::TilesTouched(const std::vector<LatLon>& g) const {
  if (g.empty()) return InvalidArgumentError("empty geometry touches no tile");
  std::set<TileId> tiles;
  RL_ASSIGN_OR_RETURN(const TileId master, MasterTile(g));
  tiles.insert(master);
  for (const LatLon& p : g) {
    RL_ASSIGN_OR_RETURN(const TileId t, TileFor(p));
    tiles.insert(t);
  }
  // Grid traversal of each segment in tile coordinates (Amanatides & Woo), so a long segment
  // that crosses a tile without a vertex in it still references that tile.
  const int64_t max_index = (int64_t{1} << level_) - 1;
  for (size_t i = 1; i < g.size(); ++i) {
    double x0, y0, x1, y1;
    ToTileXY(g[i - 1], &x0, &y0);
    ToTileXY(g[i], &x1, &y1);
    int64_t cx = static_cast<int64_t>(std::floor(x0));
    int64_t cy = static_cast<int64_t>(std::floor(y0));
    const int64_t ex = static_cast<int64_t>(std::floor(x1));
    const int64_t ey = static_cast<int64_t>(std::floor(y1));
    const double dx = x1 - x0, dy = y1 - y0;
    const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
    const double tdx = dx != 0 ? std::abs(1.0 / dx) : 1e300;
    const double tdy = dy != 0 ? std::abs(1.0 / dy) : 1e300;
    double tmx = dx != 0 ? ((sx > 0 ? (cx + 1 - x0) : (x0 - cx)) * tdx) : 1e300;
    double tmy = dy != 0 ? ((sy > 0 ? (cy + 1 - y0) : (y0 - cy)) * tdy) : 1e300;
    for (int steps = 0; (cx != ex || cy != ey) && steps < 100000; ++steps) {
      if (tmx < tmy) {
        cx += sx;
        tmx += tdx;
      } else {
        cy += sy;
        tmy += tdy;
      }
      if (cx >= 0 && cy >= 0 && cx <= max_index && cy <= max_index) {
        tiles.insert(Encode(static_cast<uint32_t>(cx), static_cast<uint32_t>(cy)));
      }
    }
  }
  return std::vector<TileId>(tiles.begin(), tiles.end());
}

std::string Tiling::Quadkey(TileId id) {
  const StatusOr<TileCoord> c = Decode(id);
  RL_CHECK(c.ok());
  const uint64_t morton = id.value() & ~(uint64_t{1} << (2 * c->level));
  std::string key(c->level, '0');
  for (int i = 0; i < c->level; ++i) {
    key[i] = static_cast<char>('0' + ((morton >> (2 * (c->level - 1 - i))) & 3u));
  }
  return key;
}

StatusOr<TileId> Tiling::ParseTileId(std::string_view text) {
  if (text.empty()) return InvalidArgumentError("empty tile id");
  if (text[0] == 'q') {
    const std::string_view digits = text.substr(1);
    if (digits.empty() || digits.size() > static_cast<size_t>(kMaxLevel)) {
      return InvalidArgumentError("tile quadkey '" + std::string(text) + "' has a bad length");
    }
    uint64_t v = 1;
    for (char ch : digits) {
      if (ch < '0' || ch > '3') {
        return InvalidArgumentError("tile quadkey '" + std::string(text) + "' has a digit outside 0-3");
      }
      v = (v << 2) | static_cast<uint64_t>(ch - '0');
    }
    return TileId(v);
  }
  uint64_t v = 0;
  if (text.size() > 20) return InvalidArgumentError("tile id '" + std::string(text) + "' is too long");
  for (char ch : text) {
    if (ch < '0' || ch > '9') {
      return InvalidArgumentError("tile id '" + std::string(text) + "' is not a decimal number");
    }
    const uint64_t digit = static_cast<uint64_t>(ch - '0');
    if (v > (UINT64_MAX - digit) / 10) {
      return InvalidArgumentError("tile id '" + std::string(text) + "' is out of range");
    }
    v = v * 10 + digit;
  }
  RL_RETURN_IF_ERROR(Decode(TileId(v)).status());
  return TileId(v);
}

}  // namespace rl::mapdb
