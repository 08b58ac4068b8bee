#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/geodesy.h"
#include "common/ids.h"
#include "common/landmark_class.h"
#include "common/status.h"
#include "common/time.h"

namespace rl::mapdb {

// Lifecycle of a landmark. Only kActive landmarks are served in tiles and bbox queries
// (unless a query asks for the others).
enum class LandmarkState { kActive = 0, kProposed = 1, kRetired = 2 };

enum class LandmarkSource { kImport = 0, kFleet = 1 };

const char* LandmarkStateName(LandmarkState s);
const char* LandmarkSourceName(LandmarkSource s);

struct Provenance {
  LandmarkSource source = LandmarkSource::kImport;
  // Stable, unique text id: "osm:node/123", "osm:way/456#corner3", "lanelet2:way/77",
  // "map:<feature id>". The store keys upserts on it.
  std::string source_id;
  std::string dataset;                 // File or batch it came from (informative, not hashed).
  std::vector<std::string> drive_ids;  // Contributing drives (fleet landmarks).
};

struct Evidence {
  int64_t observation_count = 0;
  UnixTime first_seen;                 // 0 when never observed.
  UnixTime last_seen;
};

// One landmark of the map: a physical object a radar sees (drive-log spec, "Landmark map").
// The canonical geometry is WGS84; `geometry_in_tile_m` is derived from it by the store on
// every read (the metric frame of the master tile, see Tiling::FrameDefinition) and ignored on
// writes.
struct Landmark {
  LandmarkId id;                       // Row id; 0 before the store assigned one.
  LandmarkClass landmark_class = LandmarkClass::kPole;
  std::vector<LatLon> geometry_wgs84;  // 1 point (pole/tree/corner) or >= 2 vertices (linear).
  std::vector<Eigen::Vector2d> geometry_in_tile_m;  // (east_m, north_m) in the master tile frame.
  TileId master_tile;                  // Set by the store (Tiling::MasterTile).
  // Position covariance (east, north), m^2; per vertex for polylines.
  Eigen::Matrix2d covariance_en_m2 = Eigen::Matrix2d::Identity() * 0.25;
  Provenance provenance;
  Evidence evidence;
  LandmarkState state = LandmarkState::kActive;
  Revision revision;                   // Map revision that last changed it; set by the store.
  std::string properties_json = "{}";  // Pass-through attributes, a JSON object text.
};

// Checks what a writer must get right: a source id, a geometry that fits the class
// (1 point for point classes, >= 2 distinct vertices for linear ones), finite in-range WGS84
// coordinates, a finite symmetric positive semi-definite covariance. The message names the
// source id and the field.
Status ValidateLandmark(const Landmark& landmark);

// A 64-bit hash (FNV-1a) of the content a writer controls: class, geometry, covariance,
// provenance, evidence, state and properties. Not id, master tile, revision or the derived
// tile-frame geometry. Equal content => equal hash, so re-importing a file changes nothing.
uint64_t ContentHash(const Landmark& landmark);

// The 1-sigma isotropic covariance sigma_m^2 * I.
Eigen::Matrix2d IsotropicCovariance(double sigma_m);

}  // namespace rl::mapdb
