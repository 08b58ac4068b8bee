#pragma once

#include <string>
#include <vector>

#include "common/landmark_map.h"
#include "mapdb/landmark.h"

namespace rl::mapdb {

// Landmarks as the drive-log map (common/landmark_map.h): properties.id is the source id,
// properties.sigma the root of the larger covariance eigenvalue, and properties keep the stored
// pass-through attributes plus "landmark_id", "revision", "state" and "tile".
LandmarkMap ToLandmarkMap(const std::vector<Landmark>& landmarks);

// The drive-log map GeoJSON FeatureCollection (RFC 7946) of the landmarks.
std::string LandmarksToGeoJson(const std::vector<Landmark>& landmarks, int indent = -1);

}  // namespace rl::mapdb
