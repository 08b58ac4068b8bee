#include "localizer/io/field_codecs.h"

#include <limits>
#include <string>

namespace rl::io::internal {

Status ReadTime(const CsvReader& r, int slot, Timestamp* t) {
  return r.RequiredDouble(slot, &t->seconds);
}

Status ReadSensor(const CsvReader& r, int slot, const SensorTable& sensors, Stream stream,
                  SensorId* out) {
  int64_t id = 0;
  RL_RETURN_IF_ERROR(r.RequiredInt(slot, &id));
  if (id < std::numeric_limits<int32_t>::min() || id > std::numeric_limits<int32_t>::max()) {
    return r.FieldError(slot, "sensor id " + std::to_string(id) + " is out of range");
  }
  *out = SensorId(static_cast<int32_t>(id));
  const Status known = sensors.Check(*out, stream);
  if (!known.ok()) return r.FieldError(slot, known.message());
  return Status::Ok();
}

Status ReadNonNegative(const CsvReader& r, int slot, std::optional<double>* out) {
  RL_RETURN_IF_ERROR(r.OptionalDouble(slot, out));
  if (out->has_value() && **out < 0.0) {
    return r.FieldError(slot, ShortestDouble(**out) + " is negative");
  }
  return Status::Ok();
}

Status ReadKind(const CsvReader& r, int slot, ObservationKind* kind) {
  std::string_view text;
  RL_RETURN_IF_ERROR(r.RequiredText(slot, &text));
  if (text == "point") {
    *kind = ObservationKind::kPoint;
  } else if (text == "line") {
    *kind = ObservationKind::kLine;
  } else {
    return r.FieldError(slot, "'" + std::string(text) + "' is not a kind (point, line)");
  }
  return Status::Ok();
}

Status ReadEndpoints(const CsvReader& r, int x0, int x1, ObservationKind kind,
                     Eigen::Vector2d* p0, Eigen::Vector2d* p1) {
  RL_RETURN_IF_ERROR(r.RequiredDouble(x0, &p0->x()));
  RL_RETURN_IF_ERROR(r.RequiredDouble(x0 + 1, &p0->y()));
  p1->setZero();
  if (kind == ObservationKind::kLine) {
    for (int slot : {x1, x1 + 1}) {
      if (!r.HasColumn(slot) || r.Field(slot).empty()) {
        return r.FieldError(slot, "required for kind=line");
      }
    }
    RL_RETURN_IF_ERROR(r.RequiredDouble(x1, &p1->x()));
    RL_RETURN_IF_ERROR(r.RequiredDouble(x1 + 1, &p1->y()));
  }
  return Status::Ok();
}

void AddOptional(const std::optional<double>& v, bool enabled, CsvWriter* w) {
  if (!enabled) return;
  if (v.has_value()) {
    w->AddDouble(*v);
  } else {
    w->AddEmpty();
  }
}

Status AddEndpoints(ObservationKind kind, const Eigen::Vector2d& p0, const Eigen::Vector2d& p1,
                    const OptionalColumnMask& mask, int mask_x1, CsvWriter* w) {
  w->AddDouble(p0.x());
  w->AddDouble(p0.y());
  const bool line = kind == ObservationKind::kLine;
  if (line && !(mask[mask_x1] && mask[mask_x1 + 1])) {
    return InvalidArgumentError("a kind=line record needs the columns x1 and y1");
  }
  for (int i : {0, 1}) {
    if (!mask[mask_x1 + i]) continue;
    if (line) {
      w->AddDouble(p1[i]);
    } else {
      w->AddEmpty();
    }
  }
  return Status::Ok();
}

}  // namespace rl::io::internal
