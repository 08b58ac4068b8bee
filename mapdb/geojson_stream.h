#pragma once

// A streaming reader of a GeoJSON FeatureCollection (RFC 7946): it walks the top-level object
// and its "features" array one element at a time, reading the file in chunks, and hands each
// feature, parsed on its own with json::Parse, to a callback. Memory is one chunk plus the
// largest feature, not the document tree of the whole file (a 239 MB map of 1e6 landmarks
// parsed as one json::Value took 3.5 GB).
//
// The whole document is checked as json::Parse would check it (every member of the top-level
// object is parsed, trailing text is an error), plus: the top-level "type" must be
// "FeatureCollection" and "features" an array, each present once. Errors name the byte offset,
// line and column in the file (columns count bytes), and the feature they are in.

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "common/json.h"
#include "common/status.h"
#include "mapdb/chunked_input.h"

namespace rl::mapdb {

// The document: a file read in chunks, or a text already in memory (not copied as a whole).
using GeoJsonInput = DocumentInput;

// Where a feature starts in the file.
struct FeatureLocation {
  size_t index = 0;          // Position in the "features" array, from 0.
  json::TextOrigin origin;   // Line, column and byte offset of its first character.
};

struct GeoJsonReadProgress {
  int64_t bytes_read = 0;
  int64_t bytes_total = 0;   // The file (or text) size.
  int64_t features_read = 0;
  bool done = false;         // The last call: the document was read to its end without error.
};

struct GeoJsonReadOptions {
  // Bytes read from the file at a time. Larger chunks make fewer read calls; the reader holds
  // one chunk plus the feature that spans its end.
  size_t chunk_bytes = size_t{1} << 20;
  // Called after every chunk read and once at the end (the caller throttles its output).
  std::function<void(const GeoJsonReadProgress&)> progress;
};

// Called once per element of "features", in file order, with the element parsed (any JSON
// value: a feature that is not an object is the callback's to skip). Returning an error stops
// the read; the error comes back from ReadGeoJsonFeatures with the feature's location.
using GeoJsonFeatureFn = std::function<Status(const FeatureLocation&, json::Value feature)>;

// Reads the document and calls `on_feature` for each feature. Errors: "byte B (line L,
// column C): what" for the document's structure, "feature N (line L, column C, byte B): ..."
// for a feature (a truncated file: "the file ends inside feature N ..."). Callbacks may already
// have run for the features before an error (including a top-level "type" that comes after
// the features and is not "FeatureCollection"), so callers keep their results until it returns.
Status ReadGeoJsonFeatures(const GeoJsonInput& input, const GeoJsonReadOptions& options,
                           const GeoJsonFeatureFn& on_feature);

}  // namespace rl::mapdb
