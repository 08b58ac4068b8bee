#include "common/geodesy.h"

#include <array>
#include <cstdio>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace rl {
namespace {

// Runs PROJ's own `cct` on one lon/lat and returns the projected (east, north).
bool RunCct(const std::string& proj_def, const LatLon& p, Eigen::Vector2d* out, bool inverse) {
  std::ostringstream cmd;
  cmd.precision(15);
  cmd << "echo '" << (inverse ? out->x() : p.lon_deg) << " " << (inverse ? out->y() : p.lat_deg)
      << " 0 0' | cct -d 9 " << (inverse ? "-I " : "") << proj_def << " 2>/dev/null";
  FILE* pipe = popen(cmd.str().c_str(), "r");
  if (pipe == nullptr) return false;
  std::array<char, 512> buf{};
  std::string text;
  while (fgets(buf.data(), buf.size(), pipe) != nullptr) text += buf.data();
  if (pclose(pipe) != 0) return false;
  std::istringstream in(text);
  double a = 0, b = 0;
  if (!(in >> a >> b)) return false;
  *out = {a, b};
  return true;
}

bool HaveCct() { return std::system("cct --version >/dev/null 2>&1") == 0 ||
                        std::system("command -v cct >/dev/null 2>&1") == 0; }

TEST(Geodesy, LocalFrameOriginMapsToZero) {
  const LatLon origin{53.5760, 9.9558};
  auto proj = Projection::LocalTransverseMercator(origin);
  ASSERT_TRUE(proj.ok()) << proj.status().ToString();
  auto en = (*proj)->Forward(origin);
  ASSERT_TRUE(en.ok());
  EXPECT_NEAR(en->x(), 0.0, 1e-9);
  EXPECT_NEAR(en->y(), 0.0, 1e-9);
}

TEST(Geodesy, LocalFrameAgreesWithPrepCctAndRoundTrips) {
  ASSERT_TRUE(HaveCct()) << "PROJ's cct (Debian proj-bin) is required";
  const LatLon origin{53.5760, 9.9558};
  auto proj = Projection::LocalTransverseMercator(origin);
  ASSERT_TRUE(proj.ok());
  const std::string def = LocalTransverseMercatorDefinition(origin);
  for (double dlat = -0.02; dlat <= 0.02; dlat += 0.01) {
    for (double dlon = -0.03; dlon <= 0.03; dlon += 0.015) {
      const LatLon p{origin.lat_deg + dlat, origin.lon_deg + dlon};
      auto en = (*proj)->Forward(p);
      ASSERT_TRUE(en.ok());
      Eigen::Vector2d reference;
      ASSERT_TRUE(RunCct(def, p, &reference, false));
      EXPECT_NEAR(en->x(), reference.x(), 1e-6);
      EXPECT_NEAR(en->y(), reference.y(), 1e-6);
      auto back = (*proj)->Inverse(*en);
      ASSERT_TRUE(back.ok());
      EXPECT_NEAR(back->lat_deg, p.lat_deg, 1e-10);
      EXPECT_NEAR(back->lon_deg, p.lon_deg, 1e-10);
    }
  }
}

TEST(Geodesy, UtmAgreesWithPrepCctAndRoundTrips) {
  ASSERT_TRUE(HaveCct());
  const std::array<LatLon, 4> points = {LatLon{53.5760, 9.9558}, LatLon{49.0069, 8.4037},
                                        LatLon{-33.87, 151.21}, LatLon{1.29, 103.85}};
  for (const LatLon& p : points) {
    const int zone = Projection::UtmZoneFor(p);
    const bool north = p.lat_deg >= 0.0;
    auto proj = Projection::Utm(zone, north);
    ASSERT_TRUE(proj.ok());
    auto en = (*proj)->Forward(p);
    ASSERT_TRUE(en.ok());
    Eigen::Vector2d reference;
    ASSERT_TRUE(RunCct((*proj)->definition(), p, &reference, false));
    EXPECT_NEAR(en->x(), reference.x(), 1e-5);
    EXPECT_NEAR(en->y(), reference.y(), 1e-5);
    auto back = (*proj)->Inverse(*en);
    ASSERT_TRUE(back.ok());
    EXPECT_NEAR(back->lat_deg, p.lat_deg, 1e-9);
    EXPECT_NEAR(back->lon_deg, p.lon_deg, 1e-9);
  }
  EXPECT_EQ(Projection::UtmZoneFor({53.5, 9.9}), 32);
}

TEST(Geodesy, RejectsOutOfRangeAndNaN) {
  EXPECT_EQ(ValidateLatLon({91.0, 0.0}).code(), Status::Code::kOutOfRange);
  EXPECT_EQ(ValidateLatLon({0.0, std::nan("")}).code(), Status::Code::kInvalidArgument);
  EXPECT_FALSE(Projection::LocalTransverseMercator({95.0, 0.0}).ok());
  EXPECT_FALSE(Projection::Utm(61, true).ok());
  auto proj = Projection::LocalTransverseMercator({53.5, 9.9});
  ASSERT_TRUE(proj.ok());
  EXPECT_FALSE((*proj)->Inverse({std::nan(""), 0.0}).ok());
}

}  // namespace
}  // namespace rl
