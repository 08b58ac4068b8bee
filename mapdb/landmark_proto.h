#pragma once

// Conversions between the map model (mapdb/landmark.h, mapdb/map_store.h) and the wire API
// (proto/*.proto, package rl.proto.v1). ToProto never fails; FromProto validates and names the
// field that is wrong.

#include "common/status.h"
#include "mapdb/landmark.h"
#include "mapdb/map_store.h"
#include "proto/landmark.pb.h"
#include "proto/map.pb.h"
#include "proto/tile.pb.h"

namespace rl::mapdb {

proto::v1::LandmarkClass ToProto(LandmarkClass c);
StatusOr<LandmarkClass> FromProto(proto::v1::LandmarkClass c);

void ToProto(const Landmark& landmark, proto::v1::Landmark* out);
// Checks the enums and ValidateLandmark(); geometry_in_tile_m is copied as is.
StatusOr<Landmark> FromProto(const proto::v1::Landmark& in);

void ToProto(const GeoBox& box, proto::v1::BoundingBox* out);
GeoBox FromProto(const proto::v1::BoundingBox& in);

void ToProto(const LandmarkList& list, proto::v1::LandmarkList* out);
StatusOr<LandmarkList> FromProto(const proto::v1::LandmarkList& in);

void ToProto(const Tile& tile, proto::v1::Tile* out);
StatusOr<Tile> FromProto(const proto::v1::Tile& in);

void ToProto(const TileRef& ref, proto::v1::TileRef* out);
// A TileList for refs read at `map_revision` from a tiling of `level`.
void ToProto(const std::vector<TileRef>& refs, int level, Revision map_revision,
             proto::v1::TileList* out);

void ToProto(const TileChanges& changes, proto::v1::TileChanges* out);
StatusOr<TileChanges> FromProto(const proto::v1::TileChanges& in);

void ToProto(const MapInfo& info, proto::v1::MapInfo* out);

proto::v1::ErrorCode ToProto(Status::Code code);
// The error body for a failed Status; `field` names the request parameter at fault, if any.
void ToProto(const Status& status, const std::string& field, proto::v1::Error* out);

}  // namespace rl::mapdb
