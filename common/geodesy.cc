#include "common/geodesy.h"

#include <cmath>
#include <cstdio>

#include <proj.h>

namespace rl {

struct Projection::Impl {
  PJ_CONTEXT* context = nullptr;
  PJ* transform = nullptr;  // Geographic (lon, lat degrees) -> projected (east, north).
  ~Impl() {
    if (transform != nullptr) proj_destroy(transform);
    if (context != nullptr) proj_context_destroy(context);
  }
};

Status ValidateLatLon(const LatLon& p) {
  if (!std::isfinite(p.lat_deg) || !std::isfinite(p.lon_deg)) {
    return InvalidArgumentError("latitude/longitude is not a finite number");
  }
  if (std::abs(p.lat_deg) > 90.0) {
    return OutOfRangeError("latitude " + std::to_string(p.lat_deg) + " outside [-90, 90]");
  }
  if (std::abs(p.lon_deg) > 180.0) {
    return OutOfRangeError("longitude " + std::to_string(p.lon_deg) + " outside [-180, 180]");
  }
  return Status::Ok();
}

std::string LocalTransverseMercatorDefinition(const LatLon& origin) {
  char buf[256];
  std::snprintf(buf, sizeof(buf),
                "+proj=tmerc +lat_0=%.12g +lon_0=%.12g +k_0=1 +x_0=0 +y_0=0 +ellps=WGS84",
                origin.lat_deg, origin.lon_deg);
  return buf;
}

Projection::Projection(std::unique_ptr<Impl> impl, std::string definition)
    : impl_(std::move(impl)), definition_(std::move(definition)) {}
Projection::~Projection() = default;

StatusOr<std::unique_ptr<Projection>> Projection::FromProjString(const std::string& proj_string) {
  auto impl = std::make_unique<Impl>();
  impl->context = proj_context_create();
  if (impl->context == nullptr) return InternalError("PROJ: cannot create a context");
  proj_log_level(impl->context, PJ_LOG_NONE);
  // The pipeline takes lon/lat in degrees and gives metres.
  const std::string pipeline =
      "+proj=pipeline +step +proj=unitconvert +xy_in=deg +xy_out=rad +step " + proj_string;
  impl->transform = proj_create(impl->context, pipeline.c_str());
  if (impl->transform == nullptr) {
    const int err = proj_context_errno(impl->context);
    return InvalidArgumentError("PROJ cannot build '" + proj_string +
                                "': " + proj_context_errno_string(impl->context, err));
  }
  return std::unique_ptr<Projection>(new Projection(std::move(impl), proj_string));
}

StatusOr<std::unique_ptr<Projection>> Projection::LocalTransverseMercator(const LatLon& origin) {
  RL_RETURN_IF_ERROR(ValidateLatLon(origin).WithContext("local frame origin"));
  return FromProjString(LocalTransverseMercatorDefinition(origin));
}

StatusOr<std::unique_ptr<Projection>> Projection::Utm(int zone, bool north) {
  if (zone < 1 || zone > 60) {
    return OutOfRangeError("UTM zone " + std::to_string(zone) + " outside 1..60");
  }
  std::string def = "+proj=utm +zone=" + std::to_string(zone) + " +ellps=WGS84";
  if (!north) def += " +south";
  return FromProjString(def);
}

int Projection::UtmZoneFor(const LatLon& p) {
  int zone = static_cast<int>(std::floor((p.lon_deg + 180.0) / 6.0)) + 1;
  if (zone > 60) zone = 60;
  if (zone < 1) zone = 1;
  return zone;
}

StatusOr<Eigen::Vector2d> Projection::Forward(const LatLon& p) const {
  RL_RETURN_IF_ERROR(ValidateLatLon(p));
  PJ_COORD in = proj_coord(p.lon_deg, p.lat_deg, 0.0, 0.0);
  PJ_COORD out = proj_trans(impl_->transform, PJ_FWD, in);
  if (!std::isfinite(out.xy.x) || !std::isfinite(out.xy.y) || out.xy.x == HUGE_VAL) {
    return OutOfRangeError("PROJ cannot project lat " + std::to_string(p.lat_deg) + ", lon " +
                           std::to_string(p.lon_deg) + " with '" + definition_ + "'");
  }
  return Eigen::Vector2d(out.xy.x, out.xy.y);
}

StatusOr<LatLon> Projection::Inverse(const Eigen::Vector2d& east_north_m) const {
  if (!std::isfinite(east_north_m.x()) || !std::isfinite(east_north_m.y())) {
    return InvalidArgumentError("east/north is not a finite number");
  }
  PJ_COORD in = proj_coord(east_north_m.x(), east_north_m.y(), 0.0, 0.0);
  PJ_COORD out = proj_trans(impl_->transform, PJ_INV, in);
  if (!std::isfinite(out.lp.lam) || !std::isfinite(out.lp.phi) || out.lp.lam == HUGE_VAL) {
    return OutOfRangeError("PROJ cannot invert east " + std::to_string(east_north_m.x()) +
                           ", north " + std::to_string(east_north_m.y()));
  }
  LatLon result{out.lp.phi, out.lp.lam};  // Pipeline output is in degrees after unitconvert.
  return result;
}

}  // namespace rl
