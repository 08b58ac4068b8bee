#pragma once

// Map import: OSM GeoJSON (osmtogeojson output), Lanelet2 OSM XML and the drive-log map
// GeoJSON, into a MapStore. Idempotent: landmark ids come from the source ids and upserts with
// unchanged content are no-ops, so importing the same file twice changes nothing.

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "common/landmark_class.h"
#include "common/status.h"
#include "mapdb/geojson_stream.h"
#include "mapdb/landmark.h"
#include "mapdb/map_store.h"
#include "mapdb/xml_stream.h"

namespace rl::mapdb {

// kOsmXml is plain OSM XML (OSM tags only); a file with Lanelet2 types is kLanelet2Xml. One
// reader handles both.
enum class ImportFormat { kAuto, kOsmGeoJson, kLanelet2Xml, kOsmXml, kLandmarkMapGeoJson };
const char* ImportFormatName(ImportFormat f);
StatusOr<ImportFormat> ParseImportFormat(std::string_view name);  // "auto", "osm", ...

struct ImportProgress {
  int64_t landmarks_written = 0;  // Increases from call to call; the last call has the total.
  int64_t landmarks_total = 0;    // Unique source ids to write.
  // False while landmarks_written are in a batch's open transaction (a bulk import into an
  // empty store is one batch: its rows, then the index rebuild and the commit).
  bool committed = false;
};

// Reading a file, before any landmark is written. OSM GeoJSON takes two passes over the file
// (mapdb/import_osm_geojson.h); a drive-log map one (two with --format auto when it turns out to
// be OSM); OSM and Lanelet2 XML two (mapdb/import_osm_xml.cc).
struct ImportReadProgress {
  int pass = 1;                // 1 or 2.
  int64_t bytes_read = 0;      // Of this pass.
  int64_t bytes_total = 0;     // The file size.
  int64_t features_read = 0;   // Of this pass (XML: nodes, ways and relations).
  bool done = false;           // The pass is complete.
};

struct ImportOptions {
  ImportFormat format = ImportFormat::kAuto;
  // Landmarks per transaction. Each batch that changes something is one map revision; larger
  // batches import faster, smaller ones hold the write lock for less time.
  size_t batch_size = 100000;
  // An import into an empty store (no landmark rows) is one batch whatever batch_size says: one
  // transaction and revision, which SqliteMapStore writes as a bulk load (indexes built after
  // the rows, adds logged per tile). In batches, every batch after the first inserts its source
  // ids into the whole map's source-id index in random order and rewrites most of its pages, so
  // the import time would grow with the square of the map size (mapdb/README.md, "Figures").
  bool one_batch_into_empty_store = true;
  // A building vertex is a corner when the outline turns by at least this much there; smaller
  // turns (digitising noise, curved facades) join the adjacent edges into one wall.
  double min_corner_turn_deg = 20.0;
  // 1-sigma position uncertainty of imported landmarks (an OSM position is traced from aerial
  // imagery; a Lanelet2 HD map is surveyed).
  double osm_sigma_m = 1.0;
  double lanelet2_sigma_m = 0.2;
  double landmark_map_default_sigma_m = 0.5;  // When a feature has no properties.sigma.
  // Progress output on long imports: called after each committed batch and, within a batch,
  // after every `progress_every_landmarks` landmarks written into its open transaction.
  std::function<void(const ImportProgress&)> progress;
  int64_t progress_every_landmarks = 100000;
  // Progress while a file is read: after every chunk of `read_chunk_bytes` (the caller
  // throttles its output). GeoJSON and XML are both read in chunks of this size.
  std::function<void(const ImportReadProgress&)> read_progress;
  size_t read_chunk_bytes = size_t{1} << 20;
};

struct SkippedFeature {
  std::string source_id;         // "osm:way/12" or "feature 17" when the feature has no id.
  std::string reason;
};

// Landmarks read from a file, before they are written.
struct ParsedMap {
  ImportFormat format = ImportFormat::kAuto;
  std::vector<Landmark> landmarks;
  std::vector<SkippedFeature> skipped;
  // How many landmarks each mapping rule produced ("highway=street_lamp" -> 159).
  std::map<std::string, int64_t> rule_counts;
};

struct ImportReport {
  ImportFormat format = ImportFormat::kAuto;
  std::array<int64_t, kNumLandmarkClasses> per_class{};  // Landmarks read, by class.
  std::map<std::string, int64_t> rule_counts;
  int64_t added = 0;
  int64_t modified = 0;
  int64_t unchanged = 0;
  std::vector<SkippedFeature> skipped;
  Revision first_revision;       // 0 when nothing changed.
  Revision last_revision;
};

// Detects the format of a document from its content: XML from its first character; a GeoJSON
// FeatureCollection is a drive-log map when more than half of its features name a landmark
// class in properties.class, else OSM GeoJSON.
StatusOr<ImportFormat> DetectImportFormat(std::string_view text);

// Parsers. `dataset` names the file in provenance and messages. A malformed document is an
// error naming the line and column (and for GeoJSON the byte offset and the feature); features
// that cannot become landmarks are skipped with a reason. GeoJSON is read feature by feature
// (mapdb/geojson_stream.h), XML tag by tag (mapdb/xml_stream.h), never as one document tree.
StatusOr<ParsedMap> ParseOsmGeoJson(std::string_view text, const std::string& dataset,
                                    const ImportOptions& options);
// Lanelet2 way types: curbstone -> curb; line_thin, line_thick -> lane_marking; wall; fence;
// guard_rail -> guardrail; traffic_sign, traffic_light -> a pole at the middle of the sign's
// line. Ways and nodes with OSM tags (and no Lanelet2 type) follow the OSM rules. Two passes
// over the input; memory besides the landmarks: 32 bytes per node of the file (its position).
StatusOr<ParsedMap> ParseOsmXmlMap(const XmlInput& input, const std::string& dataset,
                                   const ImportOptions& options);
StatusOr<ParsedMap> ParseOsmXmlMap(std::string_view text, const std::string& dataset,
                                   const ImportOptions& options);
StatusOr<ParsedMap> ParseLandmarkMap(std::string_view text, const std::string& dataset,
                                     const ImportOptions& options);
StatusOr<ParsedMap> ParseMapDocument(std::string_view text, const std::string& dataset,
                                     const ImportOptions& options);
// A GeoJSON FeatureCollection from a file or a text: options.format kAuto, kOsmGeoJson or
// kLandmarkMapGeoJson. With kAuto one pass reads the features both ways (as a drive-log map and
// OSM's survey pass) and keeps the drive-log result when DetectImportFormat's rule says so.
StatusOr<ParsedMap> ParseGeoJsonMap(const GeoJsonInput& input, const std::string& dataset,
                                    const ImportOptions& options);

// Writes parsed landmarks in batches. Takes `parsed` by value: pass it with std::move and the
// landmarks move into the batches instead of being copied (a 1e7 import would hold two copies).
StatusOr<ImportReport> WriteParsedMap(ParsedMap parsed, MapStore* store,
                                      const ImportOptions& options, const std::string& author);

// Reads, parses and writes a file; errors name the file. The file is streamed (memory: the
// landmarks, one chunk of the file, and for XML the node positions).
StatusOr<ImportReport> ImportMapFile(const std::string& path, MapStore* store,
                                     const ImportOptions& options);

}  // namespace rl::mapdb
