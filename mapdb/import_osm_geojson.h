#pragma once

// The OSM GeoJSON reader's two passes over a FeatureCollection, for the streaming import
// (mapdb/import.cc). A building edge is a party wall only when the neighbouring building has it
// too, and an edge on the extract's hull was cut by the extract, so the classification of a
// feature needs every feature's geometry first: pass 1 (Survey) collects the convex hull of all
// positions and the building outlines, pass 2 (Read) turns each feature into landmarks. Memory:
// the positions and building edges of the document, not its JSON tree.

#include <memory>
#include <string>

#include "common/json.h"
#include "mapdb/import.h"

namespace rl::mapdb {

class OsmGeoJsonReader {
 public:
  OsmGeoJsonReader(const std::string& dataset, const ImportOptions& options);
  ~OsmGeoJsonReader();
  OsmGeoJsonReader(const OsmGeoJsonReader&) = delete;
  OsmGeoJsonReader& operator=(const OsmGeoJsonReader&) = delete;

  // Pass 1, for every element of "features" in file order (any JSON value).
  void Survey(const json::Value& feature);
  // Pass 2, for the same elements in the same order; `index` is the position in "features".
  // Landmarks, rule counts and skipped features go into `out`.
  void Read(size_t index, const json::Value& feature, ParsedMap* out);

 private:
  struct Impl;
  const std::string dataset_;
  const ImportOptions& options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rl::mapdb
