#pragma once

#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>

#include "common/status.h"
#include "mapdb/tiling.h"
#include "server/http_types.h"

namespace rl::server {

// Strict parsers for query values. Every error message names the parameter and quotes the value,
// so a client sees exactly what was wrong ("bbox: 'abc' is not a number").

// A finite decimal number; rejects empty text, trailing characters, NaN and infinities.
StatusOr<double> ParseFiniteDouble(std::string_view text, std::string_view name);
// A decimal integer in the range of int64 / uint64; rejects signs on unsigned, fractions, blanks.
StatusOr<int64_t> ParseInt64(std::string_view text, std::string_view name);
StatusOr<uint64_t> ParseUint64(std::string_view text, std::string_view name);

// "minlon,minlat,maxlon,maxlat" (the GeoJSON / OGC order). Boxes across the antimeridian
// (minlon > maxlon) are rejected with a message that says so.
StatusOr<mapdb::GeoBox> ParseBbox(std::string_view text, std::string_view name = "bbox");

// Width x height of a box in square kilometres on the mean sphere (width at the box's middle latitude).
double BoxAreaKm2(const mapdb::GeoBox& box);

// The first value of a required parameter, or an InvalidArgument error naming it.
StatusOr<std::string> RequireQuery(const Request& request, std::string_view name);

// Fails on the first query parameter not in `allowed` ("unknown query parameter 'bboxx'; this
// endpoint takes bbox, format") and on a parameter given twice, so that typos and ambiguous
// requests do not silently select defaults.
Status CheckQueryKeys(const Request& request, std::initializer_list<std::string_view> allowed);

}  // namespace rl::server
