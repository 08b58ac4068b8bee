// Row formats of the localizer outputs (drive-log spec, "Outputs of the localizer"):
// poses.csv, odometry.csv, features.csv.

#include <limits>

#include "localizer/io/field_codecs.h"
#include "localizer/io/stream_formats.h"

namespace rl::io {

using internal::AddEndpoints;
using internal::AddOptional;
using internal::ReadEndpoints;
using internal::ReadKind;
using internal::ReadNonNegative;
using internal::ReadTime;

// ---- poses.csv: t, east, north, yaw [, cov_ee, cov_en, cov_nn, cov_yy, source]

const CsvColumns& PosesCsv::Columns() {
  static const CsvColumns c{{"t", "east", "north", "yaw"},
                            {"cov_ee", "cov_en", "cov_nn", "cov_yy", "source"}};
  return c;
}

Status PosesCsv::Parse(const CsvReader& r, const SensorTable&, PoseEstimate* out) {
  RL_RETURN_IF_ERROR(ReadTime(r, 0, &out->t));
  double east = 0.0, north = 0.0, yaw = 0.0;
  RL_RETURN_IF_ERROR(r.RequiredDouble(1, &east));
  RL_RETURN_IF_ERROR(r.RequiredDouble(2, &north));
  RL_RETURN_IF_ERROR(r.RequiredDouble(3, &yaw));
  out->T_map_vehicle = SE2(east, north, yaw);
  std::optional<double> cov[4];
  int num_cov = 0;
  for (int i = 0; i < 4; ++i) {
    RL_RETURN_IF_ERROR(r.OptionalDouble(4 + i, &cov[i]));
    num_cov += cov[i].has_value() ? 1 : 0;
  }
  out->covariance.reset();
  if (num_cov != 0 && num_cov != 4) {
    for (int i = 0; i < 4; ++i) {
      if (!cov[i]) {
        return r.FieldError(4 + i, "empty while other covariance fields are given "
                                   "(cov_ee, cov_en, cov_nn, cov_yy come together)");
      }
    }
  }
  if (num_cov == 4) {
    Eigen::Matrix3d c = Eigen::Matrix3d::Zero();  // (east, north, yaw); yaw cross terms: 0.
    c(0, 0) = *cov[0];
    c(0, 1) = c(1, 0) = *cov[1];
    c(1, 1) = *cov[2];
    c(2, 2) = *cov[3];
    out->covariance = c;
  }
  out->source = std::string(r.Field(8));
  return Status::Ok();
}

Status PosesCsv::Format(const PoseEstimate& p, const OptionalColumnMask& mask, CsvWriter* w) {
  w->AddDouble(p.t.seconds);
  w->AddDouble(p.T_map_vehicle.x());
  w->AddDouble(p.T_map_vehicle.y());
  w->AddDouble(p.T_map_vehicle.yaw());
  const std::optional<Eigen::Matrix3d>& c = p.covariance;
  AddOptional(c ? std::optional<double>((*c)(0, 0)) : std::nullopt, mask[0], w);
  AddOptional(c ? std::optional<double>((*c)(0, 1)) : std::nullopt, mask[1], w);
  AddOptional(c ? std::optional<double>((*c)(1, 1)) : std::nullopt, mask[2], w);
  AddOptional(c ? std::optional<double>((*c)(2, 2)) : std::nullopt, mask[3], w);
  if (mask[4]) w->AddText(p.source);
  return Status::Ok();
}

// ---- odometry.csv: t, vx, vy, yaw_rate [, status]

const CsvColumns& OdometryCsv::Columns() {
  static const CsvColumns c{{"t", "vx", "vy", "yaw_rate"}, {"status"}};
  return c;
}

Status OdometryCsv::Parse(const CsvReader& r, const SensorTable&, OdometrySample* out) {
  RL_RETURN_IF_ERROR(ReadTime(r, 0, &out->t));
  RL_RETURN_IF_ERROR(r.RequiredDouble(1, &out->vx_mps));
  RL_RETURN_IF_ERROR(r.RequiredDouble(2, &out->vy_mps));
  RL_RETURN_IF_ERROR(r.RequiredDouble(3, &out->yaw_rate_radps));
  const std::string_view status = r.Field(4);
  out->status.reset();
  if (!status.empty()) {
    out->status = ParseOdometryStatus(status);
    if (!out->status) {
      return r.FieldError(4, "'" + std::string(status) +
                                 "' is not a status (ok, predicted, failed)");
    }
  }
  return Status::Ok();
}

Status OdometryCsv::Format(const OdometrySample& s, const OptionalColumnMask& mask, CsvWriter* w) {
  w->AddDouble(s.t.seconds);
  w->AddDouble(s.vx_mps);
  w->AddDouble(s.vy_mps);
  w->AddDouble(s.yaw_rate_radps);
  if (mask[0]) w->AddText(s.status ? OdometryStatusName(*s.status) : "");
  return Status::Ok();
}

// ---- features.csv: t, kind, x0, y0 [, x1, y1, sigma, n_points]

const CsvColumns& FeaturesCsv::Columns() {
  static const CsvColumns c{{"t", "kind", "x0", "y0"}, {"x1", "y1", "sigma", "n_points"}};
  return c;
}

Status FeaturesCsv::Parse(const CsvReader& r, const SensorTable&, FeatureRecord* out) {
  RL_RETURN_IF_ERROR(ReadTime(r, 0, &out->t));
  RL_RETURN_IF_ERROR(ReadKind(r, 1, &out->kind));
  RL_RETURN_IF_ERROR(
      ReadEndpoints(r, 2, 4, out->kind, &out->p0_in_vehicle, &out->p1_in_vehicle));
  RL_RETURN_IF_ERROR(ReadNonNegative(r, 6, &out->sigma_m));
  std::optional<int64_t> n;
  RL_RETURN_IF_ERROR(r.OptionalInt(7, &n));
  if (n && (*n < 0 || *n > std::numeric_limits<int>::max())) {
    return r.FieldError(7, std::to_string(*n) + " is not a point count");
  }
  out->n_points = n ? std::optional<int>(static_cast<int>(*n)) : std::nullopt;
  return Status::Ok();
}

Status FeaturesCsv::Format(const FeatureRecord& f, const OptionalColumnMask& mask, CsvWriter* w) {
  w->AddDouble(f.t.seconds);
  w->AddText(ObservationKindName(f.kind));
  RL_RETURN_IF_ERROR(AddEndpoints(f.kind, f.p0_in_vehicle, f.p1_in_vehicle, mask, 0, w));
  AddOptional(f.sigma_m, mask[2], w);
  if (mask[3]) {
    if (f.n_points) {
      w->AddInt(*f.n_points);
    } else {
      w->AddEmpty();
    }
  }
  return Status::Ok();
}

}  // namespace rl::io
