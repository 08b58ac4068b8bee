#include "mapdb/landmark_proto.h"

#include <string>

namespace rl::mapdb {
namespace pb = ::rl::proto::v1;

pb::LandmarkClass ToProto(LandmarkClass c) {
  return static_cast<pb::LandmarkClass>(static_cast<int>(c) + 1);
}

StatusOr<LandmarkClass> FromProto(pb::LandmarkClass c) {
  const int v = static_cast<int>(c) - 1;
  if (v < 0 || v >= kNumLandmarkClasses) {
    return InvalidArgumentError("landmark_class " + std::to_string(static_cast<int>(c)) +
                                " is not a landmark class");
  }
  return static_cast<LandmarkClass>(v);
}

namespace {

pb::LandmarkState StateToProto(LandmarkState s) {
  return static_cast<pb::LandmarkState>(static_cast<int>(s) + 1);
}

StatusOr<LandmarkState> StateFromProto(pb::LandmarkState s) {
  switch (s) {
    case pb::LANDMARK_STATE_ACTIVE: return LandmarkState::kActive;
    case pb::LANDMARK_STATE_PROPOSED: return LandmarkState::kProposed;
    case pb::LANDMARK_STATE_RETIRED: return LandmarkState::kRetired;
    default: return InvalidArgumentError("state " + std::to_string(static_cast<int>(s)) + " is unknown");
  }
}

pb::LandmarkSource SourceToProto(LandmarkSource s) {
  return s == LandmarkSource::kFleet ? pb::LANDMARK_SOURCE_FLEET : pb::LANDMARK_SOURCE_IMPORT;
}

StatusOr<LandmarkSource> SourceFromProto(pb::LandmarkSource s) {
  switch (s) {
    case pb::LANDMARK_SOURCE_IMPORT: return LandmarkSource::kImport;
    case pb::LANDMARK_SOURCE_FLEET: return LandmarkSource::kFleet;
    default:
      return InvalidArgumentError("provenance.source " + std::to_string(static_cast<int>(s)) +
                                  " is unknown");
  }
}

void BorderRefToProto(const BorderRef& r, pb::BorderRef* out) {
  out->set_landmark_id(r.landmark_id.value());
  out->set_master_tile(r.master_tile.value());
}

BorderRef BorderRefFromProto(const pb::BorderRef& r) {
  return BorderRef{LandmarkId(r.landmark_id()), TileId(r.master_tile())};
}

StatusOr<std::vector<Landmark>> LandmarksFromProto(
    const google::protobuf::RepeatedPtrField<pb::Landmark>& in, const std::string& field) {
  std::vector<Landmark> out;
  out.reserve(in.size());
  for (int i = 0; i < in.size(); ++i) {
    StatusOr<Landmark> l = FromProto(in.Get(i));
    if (!l.ok()) return l.status().WithContext(field + "[" + std::to_string(i) + "]");
    out.push_back(std::move(l).value());
  }
  return out;
}

}  // namespace

void ToProto(const Landmark& l, pb::Landmark* out) {
  out->Clear();
  out->set_id(l.id.value());
  out->set_landmark_class(ToProto(l.landmark_class));
  for (const LatLon& p : l.geometry_wgs84) {
    pb::LatLon* q = out->add_geometry_wgs84();
    q->set_lat_deg(p.lat_deg);
    q->set_lon_deg(p.lon_deg);
  }
  for (const Eigen::Vector2d& p : l.geometry_in_tile_m) {
    pb::PointEN* q = out->add_geometry_in_tile_m();
    q->set_east_m(p.x());
    q->set_north_m(p.y());
  }
  out->set_master_tile(l.master_tile.value());
  pb::Covariance2* c = out->mutable_covariance();
  c->set_ee_m2(l.covariance_en_m2(0, 0));
  c->set_en_m2(l.covariance_en_m2(0, 1));
  c->set_nn_m2(l.covariance_en_m2(1, 1));
  pb::Provenance* prov = out->mutable_provenance();
  prov->set_source(SourceToProto(l.provenance.source));
  prov->set_source_id(l.provenance.source_id);
  prov->set_dataset(l.provenance.dataset);
  for (const std::string& d : l.provenance.drive_ids) prov->add_drive_ids(d);
  pb::Evidence* ev = out->mutable_evidence();
  ev->set_observation_count(l.evidence.observation_count);
  ev->set_first_seen_unix_s(l.evidence.first_seen.seconds);
  ev->set_last_seen_unix_s(l.evidence.last_seen.seconds);
  out->set_state(StateToProto(l.state));
  out->set_revision(l.revision.value());
  out->set_properties_json(l.properties_json);
}

StatusOr<Landmark> FromProto(const pb::Landmark& in) {
  Landmark l;
  l.id = LandmarkId(in.id());
  RL_ASSIGN_OR_RETURN(l.landmark_class, FromProto(in.landmark_class()));
  for (const pb::LatLon& p : in.geometry_wgs84()) {
    l.geometry_wgs84.push_back(LatLon{p.lat_deg(), p.lon_deg()});
  }
  for (const pb::PointEN& p : in.geometry_in_tile_m()) {
    l.geometry_in_tile_m.emplace_back(p.east_m(), p.north_m());
  }
  l.master_tile = TileId(in.master_tile());
  l.covariance_en_m2 << in.covariance().ee_m2(), in.covariance().en_m2(), in.covariance().en_m2(),
      in.covariance().nn_m2();
  RL_ASSIGN_OR_RETURN(l.provenance.source, SourceFromProto(in.provenance().source()));
  l.provenance.source_id = in.provenance().source_id();
  l.provenance.dataset = in.provenance().dataset();
  l.provenance.drive_ids.assign(in.provenance().drive_ids().begin(),
                                in.provenance().drive_ids().end());
  l.evidence.observation_count = in.evidence().observation_count();
  l.evidence.first_seen = UnixTime{in.evidence().first_seen_unix_s()};
  l.evidence.last_seen = UnixTime{in.evidence().last_seen_unix_s()};
  RL_ASSIGN_OR_RETURN(l.state, StateFromProto(in.state()));
  l.revision = Revision(in.revision());
  l.properties_json = in.properties_json().empty() ? "{}" : in.properties_json();
  RL_RETURN_IF_ERROR(ValidateLandmark(l));
  return l;
}

void ToProto(const GeoBox& b, pb::BoundingBox* out) {
  out->set_min_lon_deg(b.min_lon_deg);
  out->set_min_lat_deg(b.min_lat_deg);
  out->set_max_lon_deg(b.max_lon_deg);
  out->set_max_lat_deg(b.max_lat_deg);
}

GeoBox FromProto(const pb::BoundingBox& in) {
  return GeoBox{in.min_lon_deg(), in.min_lat_deg(), in.max_lon_deg(), in.max_lat_deg()};
}

void ToProto(const LandmarkList& list, pb::LandmarkList* out) {
  out->Clear();
  for (const Landmark& l : list.landmarks) ToProto(l, out->add_landmarks());
  out->set_truncated(list.truncated);
  out->set_map_revision(list.map_revision.value());
}

StatusOr<LandmarkList> FromProto(const pb::LandmarkList& in) {
  LandmarkList list;
  RL_ASSIGN_OR_RETURN(list.landmarks, LandmarksFromProto(in.landmarks(), "landmarks"));
  list.truncated = in.truncated();
  list.map_revision = Revision(in.map_revision());
  return list;
}

void ToProto(const Tile& t, pb::Tile* out) {
  out->Clear();
  out->set_id(t.id.value());
  out->set_level(t.coord.level);
  out->set_x(t.coord.x);
  out->set_y(t.coord.y);
  out->set_quadkey(Tiling::Quadkey(t.id));
  out->set_revision(t.revision.value());
  ToProto(t.bounds, out->mutable_bounds());
  out->mutable_frame()->mutable_origin()->set_lat_deg(t.frame_origin.lat_deg);
  out->mutable_frame()->mutable_origin()->set_lon_deg(t.frame_origin.lon_deg);
  out->mutable_frame()->set_proj_definition(t.frame_definition);
  for (const Landmark& l : t.landmarks) ToProto(l, out->add_landmarks());
  for (const BorderRef& r : t.border_refs) BorderRefToProto(r, out->add_border_refs());
}

StatusOr<Tile> FromProto(const pb::Tile& in) {
  Tile t;
  t.id = TileId(in.id());
  RL_ASSIGN_OR_RETURN(t.coord, Tiling::Decode(t.id));
  t.revision = Revision(in.revision());
  t.bounds = FromProto(in.bounds());
  t.frame_origin = LatLon{in.frame().origin().lat_deg(), in.frame().origin().lon_deg()};
  t.frame_definition = in.frame().proj_definition();
  RL_ASSIGN_OR_RETURN(t.landmarks, LandmarksFromProto(in.landmarks(), "tile.landmarks"));
  for (const pb::BorderRef& r : in.border_refs()) t.border_refs.push_back(BorderRefFromProto(r));
  return t;
}

void ToProto(const TileRef& ref, pb::TileRef* out) {
  out->set_id(ref.id.value());
  out->set_revision(ref.revision.value());
}

void ToProto(const std::vector<TileRef>& refs, int level, Revision map_revision,
             pb::TileList* out) {
  out->Clear();
  for (const TileRef& r : refs) ToProto(r, out->add_tiles());
  out->set_level(level);
  out->set_map_revision(map_revision.value());
}

void ToProto(const TileChanges& c, pb::TileChanges* out) {
  out->Clear();
  out->set_tile_id(c.tile_id.value());
  out->set_since_revision(c.since_revision.value());
  out->set_to_revision(c.to_revision.value());
  for (const Landmark& l : c.added) ToProto(l, out->add_added());
  for (const Landmark& l : c.changed) ToProto(l, out->add_changed());
  for (LandmarkId id : c.removed_ids) out->add_removed_ids(id.value());
  for (const BorderRef& r : c.border_refs) BorderRefToProto(r, out->add_border_refs());
}

StatusOr<TileChanges> FromProto(const pb::TileChanges& in) {
  TileChanges c;
  c.tile_id = TileId(in.tile_id());
  c.since_revision = Revision(in.since_revision());
  c.to_revision = Revision(in.to_revision());
  RL_ASSIGN_OR_RETURN(c.added, LandmarksFromProto(in.added(), "added"));
  RL_ASSIGN_OR_RETURN(c.changed, LandmarksFromProto(in.changed(), "changed"));
  for (int64_t id : in.removed_ids()) c.removed_ids.push_back(LandmarkId(id));
  for (const pb::BorderRef& r : in.border_refs()) c.border_refs.push_back(BorderRefFromProto(r));
  return c;
}

void ToProto(const MapInfo& info, pb::MapInfo* out) {
  out->Clear();
  out->set_revision(info.revision.value());
  if (info.bounds.has_value()) ToProto(*info.bounds, out->mutable_bounds());
  for (LandmarkClass c : AllLandmarkClasses()) {
    pb::ClassCount* cc = out->add_counts();
    cc->set_landmark_class(ToProto(c));
    cc->set_count(info.active_per_class[static_cast<int>(c)]);
  }
  out->set_landmark_count(info.landmark_count);
  out->set_tile_count(info.tile_count);
  out->set_tile_level(info.tile_level);
  out->set_schema_version(info.schema_version);
  out->set_db_size_bytes(info.db_size_bytes);
}

pb::ErrorCode ToProto(Status::Code code) {
  switch (code) {
    case Status::Code::kOk: return pb::ERROR_CODE_UNSPECIFIED;
    case Status::Code::kInvalidArgument: return pb::ERROR_CODE_INVALID_ARGUMENT;
    case Status::Code::kNotFound: return pb::ERROR_CODE_NOT_FOUND;
    case Status::Code::kAlreadyExists: return pb::ERROR_CODE_ALREADY_EXISTS;
    case Status::Code::kFailedPrecondition: return pb::ERROR_CODE_FAILED_PRECONDITION;
    case Status::Code::kOutOfRange: return pb::ERROR_CODE_OUT_OF_RANGE;
    case Status::Code::kUnavailable: return pb::ERROR_CODE_UNAVAILABLE;
    case Status::Code::kDataLoss: return pb::ERROR_CODE_DATA_LOSS;
    case Status::Code::kPermissionDenied: return pb::ERROR_CODE_PERMISSION_DENIED;
    case Status::Code::kResourceExhausted: return pb::ERROR_CODE_RESOURCE_EXHAUSTED;
    case Status::Code::kInternal: return pb::ERROR_CODE_INTERNAL;
  }
  return pb::ERROR_CODE_INTERNAL;
}

void ToProto(const Status& status, const std::string& field, pb::Error* out) {
  out->Clear();
  out->set_code(ToProto(status.code()));
  out->set_message(status.message());
  out->set_field(field);
}

}  // namespace rl::mapdb
