#include "mapdb/import.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <unordered_map>
#include <utility>

#include "common/json.h"
#include "common/landmark_map.h"

namespace rl::mapdb {
namespace {

// Properties the store adds on export (mapdb/export_geojson.h) or the format defines; dropped
// on import so that an exported map re-imports as unchanged.
constexpr const char* kManagedProperties[] = {"id", "class", "sigma", "landmark_id",
                                              "revision", "state", "tile"};

std::string Basename(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

size_t FirstContent(std::string_view text) {
  size_t i = 0;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") i = 3;  // UTF-8 byte order mark.
  while (i < text.size() && (text[i] == ' ' || text[i] == '\n' || text[i] == '\r' || text[i] == '\t')) ++i;
  return i;
}

}  // namespace

const char* ImportFormatName(ImportFormat f) {
  switch (f) {
    case ImportFormat::kAuto: return "auto";
    case ImportFormat::kOsmGeoJson: return "osm-geojson";
    case ImportFormat::kLanelet2Xml: return "lanelet2";
    case ImportFormat::kOsmXml: return "osm-xml";
    case ImportFormat::kLandmarkMapGeoJson: return "landmark-map";
  }
  return "unknown";
}

StatusOr<ImportFormat> ParseImportFormat(std::string_view name) {
  for (ImportFormat f : {ImportFormat::kAuto, ImportFormat::kOsmGeoJson, ImportFormat::kLanelet2Xml,
                         ImportFormat::kOsmXml, ImportFormat::kLandmarkMapGeoJson}) {
    if (name == ImportFormatName(f)) return f;
  }
  return InvalidArgumentError("unknown format '" + std::string(name) +
                              "' (auto, osm-geojson, lanelet2, osm-xml, landmark-map)");
}

StatusOr<ImportFormat> DetectImportFormat(std::string_view text) {
  const size_t i = FirstContent(text);
  if (i >= text.size()) return InvalidArgumentError("the file is empty");
  if (text[i] == '<') return ImportFormat::kOsmXml;  // ParseOsmXmlMap tells Lanelet2 apart.
  if (text[i] != '{') {
    return InvalidArgumentError("neither JSON nor XML: the file starts with '" +
                                std::string(1, text[i]) + "'");
  }
  RL_ASSIGN_OR_RETURN(const json::Value doc, json::Parse(text));
  const json::Value* features = doc.Find("features");
  if (features == nullptr || !features->is_array()) {
    return InvalidArgumentError("JSON without a 'features' array: not a GeoJSON FeatureCollection");
  }
  // A drive-log map names a landmark class on (most of) its features; OSM GeoJSON has OSM tags.
  size_t with_class = 0;
  for (const json::Value& f : features->as_array()) {
    const json::Value* props = f.Find("properties");
    const json::Value* cls = props != nullptr ? props->Find("class") : nullptr;
    if (cls != nullptr && cls->is_string() && ParseLandmarkClass(cls->as_string())) ++with_class;
  }
  const size_t n = features->as_array().size();
  if (n > 0 && with_class * 2 > n) return ImportFormat::kLandmarkMapGeoJson;
  return ImportFormat::kOsmGeoJson;
}

StatusOr<ParsedMap> ParseLandmarkMap(std::string_view text, const std::string& dataset,
                                     const ImportOptions& options) {
  std::vector<rl::SkippedFeature> skipped;
  StatusOr<LandmarkMap> map = ParseLandmarkMapGeoJson(text, &skipped);
  if (!map.ok()) return map.status().WithContext(dataset);
  ParsedMap out;
  out.format = ImportFormat::kLandmarkMapGeoJson;
  for (const rl::SkippedFeature& s : skipped) {
    out.skipped.push_back(mapdb::SkippedFeature{
        s.id.empty() ? "feature " + std::to_string(s.index) : s.id, s.reason});
  }
  for (const MapFeature& f : map->features) {
    Landmark l;
    l.landmark_class = f.landmark_class;
    l.geometry_wgs84 = f.geometry;
    l.covariance_en_m2 = IsotropicCovariance(f.sigma_m.value_or(options.landmark_map_default_sigma_m));
    l.provenance.source_id = f.id;
    l.provenance.dataset = dataset;
    json::Value props = json::Value::MakeObject();
    if (f.properties.is_object()) {
      for (const auto& [k, v] : f.properties.as_object()) {
        bool managed = false;
        for (const char* m : kManagedProperties) managed = managed || k == m;
        if (!managed) props[k] = v;
      }
    }
    l.properties_json = json::Serialize(props);
    out.landmarks.push_back(std::move(l));
    ++out.rule_counts[std::string("class=") + std::string(LandmarkClassName(f.landmark_class))];
  }
  return out;
}

StatusOr<ParsedMap> ParseMapDocument(std::string_view text, const std::string& dataset,
                                     const ImportOptions& options) {
  ImportFormat format = options.format;
  if (format == ImportFormat::kAuto) {
    StatusOr<ImportFormat> detected = DetectImportFormat(text);
    if (!detected.ok()) return detected.status().WithContext(dataset);
    format = detected.value();
  }
  switch (format) {
    case ImportFormat::kOsmGeoJson: return ParseOsmGeoJson(text, dataset, options);
    case ImportFormat::kLanelet2Xml:
    case ImportFormat::kOsmXml: return ParseOsmXmlMap(text, dataset, options);
    case ImportFormat::kLandmarkMapGeoJson: return ParseLandmarkMap(text, dataset, options);
    case ImportFormat::kAuto: break;
  }
  return InternalError("no parser for format " + std::string(ImportFormatName(format)));
}

StatusOr<ImportReport> WriteParsedMap(ParsedMap parsed, MapStore* store,
                                      const ImportOptions& options, const std::string& author) {
  if (options.batch_size == 0) return InvalidArgumentError("batch_size must be > 0");
  ImportReport report;
  report.format = parsed.format;
  report.rule_counts = std::move(parsed.rule_counts);
  report.skipped = std::move(parsed.skipped);
  // One upsert per source id (the last one wins), so a re-import is a no-op.
  std::unordered_map<std::string, size_t> last;
  for (size_t i = 0; i < parsed.landmarks.size(); ++i) last[parsed.landmarks[i].provenance.source_id] = i;
  std::vector<Landmark*> unique;  // Into parsed.landmarks; each moves into its batch.
  unique.reserve(last.size());
  for (size_t i = 0; i < parsed.landmarks.size(); ++i) {
    Landmark& l = parsed.landmarks[i];
    if (last[l.provenance.source_id] != i) {
      report.skipped.push_back({l.provenance.source_id, "duplicate source id (a later feature wins)"});
      continue;
    }
    unique.push_back(&l);
    ++report.per_class[static_cast<int>(l.landmark_class)];
  }
  // Written in tile (Morton) order across batches, not only within one (MapStore::Apply): the
  // store clusters rows by tile, so each batch then extends a few key ranges instead of
  // touching every tile of a region-wide file.
  {
    std::vector<std::pair<uint64_t, Landmark*>> keyed;
    keyed.reserve(unique.size());
    for (Landmark* l : unique) {
      uint64_t key = 0;  // A landmark without a tile fails in Apply with its reason.
      if (!l->geometry_wgs84.empty()) {
        const StatusOr<TileId> t = store->tiling().TileFor(Tiling::Anchor(l->geometry_wgs84));
        if (t.ok()) key = t->value();
      }
      keyed.emplace_back(key, l);
    }
    std::stable_sort(keyed.begin(), keyed.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    for (size_t i = 0; i < keyed.size(); ++i) unique[i] = keyed[i].second;
  }
  size_t batch_size = options.batch_size;
  if (options.one_batch_into_empty_store) {
    RL_ASSIGN_OR_RETURN(const MapInfo info, store->GetMapInfo());
    if (info.total_landmark_rows == 0) batch_size = std::max<size_t>(1, unique.size());
  }
  ImportProgress progress;
  progress.landmarks_total = static_cast<int64_t>(unique.size());
  const std::string comment =
      "import of " + (unique.empty() ? std::string() : unique[0]->provenance.dataset);
  for (size_t start = 0; start < unique.size(); start += batch_size) {
    const size_t end = std::min(unique.size(), start + batch_size);
    EditBatch batch;
    batch.author = author;
    batch.comment = comment;
    batch.upserts.reserve(end - start);
    for (size_t i = start; i < end; ++i) batch.upserts.push_back(std::move(*unique[i]));
    if (options.progress) {
      batch.progress_every_upserts = std::max<int64_t>(1, options.progress_every_landmarks);
      batch.progress = [&options, &progress, start](int64_t upserts_written) {
        progress.landmarks_written = static_cast<int64_t>(start) + upserts_written;
        progress.committed = false;
        options.progress(progress);
      };
    }
    StatusOr<EditResult> r = store->Apply(batch);
    if (!r.ok()) return r.status().WithContext("import batch at landmark " + std::to_string(start));
    report.added += r->added;
    report.modified += r->modified;
    report.unchanged += r->unchanged;
    if (r->added + r->modified > 0) {
      if (report.first_revision.value() == 0) report.first_revision = r->revision;
      report.last_revision = r->revision;
    }
    progress.landmarks_written = static_cast<int64_t>(end);
    progress.committed = true;
    if (options.progress) options.progress(progress);
  }
  return report;
}

StatusOr<ImportReport> ImportMapFile(const std::string& path, MapStore* store,
                                     const ImportOptions& options) {
  ParsedMap parsed;
  {
    // The file text lives only while it is parsed (one copy: read straight into the string).
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) return NotFoundError("cannot open '" + path + "'");
    const std::streamoff size = in.tellg();
    if (size < 0) return DataLossError("cannot read '" + path + "'");
    std::string text(static_cast<size_t>(size), '\0');
    in.seekg(0);
    in.read(text.data(), size);
    if (in.gcount() != size) return DataLossError("cannot read '" + path + "'");
    RL_ASSIGN_OR_RETURN(parsed, ParseMapDocument(text, path, options));
  }
  for (Landmark& l : parsed.landmarks) l.provenance.dataset = Basename(path);
  return WriteParsedMap(std::move(parsed), store, options, "mapctl import");
}

}  // namespace rl::mapdb
