#include "mapdb/import.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <unordered_map>
#include <utility>

#include "common/json.h"
#include "common/landmark_map.h"
#include "mapdb/import_osm_geojson.h"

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

// DetectImportFormat's rule: a drive-log map names a landmark class on (most of) its features;
// OSM GeoJSON has OSM tags.
bool NamesLandmarkClass(const json::Value& f) {
  const json::Value* props = f.Find("properties");
  const json::Value* cls = props != nullptr ? props->Find("class") : nullptr;
  return cls != nullptr && cls->is_string() && ParseLandmarkClass(cls->as_string()).has_value();
}

bool IsLandmarkMap(size_t features_with_class, size_t features) {
  return features > 0 && features_with_class * 2 > features;
}

// One feature of a drive-log map into `out` (landmarks, or a skip with the reason).
void ReadLandmarkMapFeature(size_t index, const json::Value& feature, const std::string& dataset,
                            const ImportOptions& options, ParsedMap* out) {
  LandmarkMap one;
  std::vector<rl::SkippedFeature> skipped;
  AppendLandmarkMapFeature(index, feature, &one, &skipped);
  for (const rl::SkippedFeature& s : skipped) {
    out->skipped.push_back(mapdb::SkippedFeature{
        s.id.empty() ? "feature " + std::to_string(s.index) : s.id, s.reason});
  }
  for (MapFeature& f : one.features) {
    Landmark l;
    l.landmark_class = f.landmark_class;
    l.geometry_wgs84 = std::move(f.geometry);
    l.covariance_en_m2 = IsotropicCovariance(f.sigma_m.value_or(options.landmark_map_default_sigma_m));
    l.provenance.source_id = std::move(f.id);
    l.provenance.dataset = dataset;
    json::Value props = json::Value::MakeObject();
    if (f.properties.is_object()) {
      for (auto& [k, v] : f.properties.as_object()) {
        bool managed = false;
        for (const char* m : kManagedProperties) managed = managed || k == m;
        if (!managed) props[k] = std::move(v);
      }
    }
    l.properties_json = json::Serialize(props);
    ++out->rule_counts[std::string("class=") + std::string(LandmarkClassName(l.landmark_class))];
    out->landmarks.push_back(std::move(l));
  }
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
  size_t with_class = 0, n = 0;
  RL_RETURN_IF_ERROR(ReadGeoJsonFeatures(GeoJsonInput::Text(text), {},
                                         [&](const FeatureLocation&, json::Value f) {
                                           ++n;
                                           with_class += NamesLandmarkClass(f);
                                           return Status::Ok();
                                         }));
  return IsLandmarkMap(with_class, n) ? ImportFormat::kLandmarkMapGeoJson : ImportFormat::kOsmGeoJson;
}

StatusOr<ParsedMap> ParseGeoJsonMap(const GeoJsonInput& input, const std::string& dataset,
                                    const ImportOptions& options) {
  const ImportFormat format = options.format;
  if (format != ImportFormat::kAuto && format != ImportFormat::kOsmGeoJson &&
      format != ImportFormat::kLandmarkMapGeoJson) {
    return InvalidArgumentError(std::string("format ") + ImportFormatName(format) + " is not GeoJSON");
  }
  GeoJsonReadOptions read;
  read.chunk_bytes = options.read_chunk_bytes;
  auto progress_of_pass = [&options](int pass) -> std::function<void(const GeoJsonReadProgress&)> {
    if (!options.read_progress) return nullptr;
    return [&options, pass](const GeoJsonReadProgress& p) {
      options.read_progress(ImportReadProgress{pass, p.bytes_read, p.bytes_total, p.features_read, p.done});
    };
  };
  // Pass 1: as a drive-log map (unless the format is OSM) and OSM's survey (unless it is a
  // drive-log map), so that a drive-log map is read once even when the format is detected.
  ParsedMap drive_log;
  drive_log.format = ImportFormat::kLandmarkMapGeoJson;
  std::unique_ptr<OsmGeoJsonReader> osm;
  if (format != ImportFormat::kLandmarkMapGeoJson) osm = std::make_unique<OsmGeoJsonReader>(dataset, options);
  size_t with_class = 0, n = 0;
  read.progress = progress_of_pass(1);
  Status st = ReadGeoJsonFeatures(input, read, [&](const FeatureLocation& at, json::Value f) {
    ++n;
    if (format != ImportFormat::kOsmGeoJson) {
      with_class += NamesLandmarkClass(f);
      ReadLandmarkMapFeature(at.index, f, dataset, options, &drive_log);
    }
    if (osm != nullptr) osm->Survey(f);
    return Status::Ok();
  });
  if (!st.ok()) return st.WithContext(dataset);
  if (format == ImportFormat::kLandmarkMapGeoJson ||
      (format == ImportFormat::kAuto && IsLandmarkMap(with_class, n))) {
    return drive_log;
  }
  drive_log = ParsedMap();
  // Pass 2: OSM features into landmarks.
  ParsedMap out;
  out.format = ImportFormat::kOsmGeoJson;
  read.progress = progress_of_pass(2);
  st = ReadGeoJsonFeatures(input, read, [&](const FeatureLocation& at, json::Value f) {
    osm->Read(at.index, f, &out);
    return Status::Ok();
  });
  if (!st.ok()) return st.WithContext(dataset);
  return out;
}

StatusOr<ParsedMap> ParseOsmGeoJson(std::string_view text, const std::string& dataset,
                                    const ImportOptions& options) {
  ImportOptions o = options;
  o.format = ImportFormat::kOsmGeoJson;
  return ParseGeoJsonMap(GeoJsonInput::Text(text), dataset, o);
}

StatusOr<ParsedMap> ParseLandmarkMap(std::string_view text, const std::string& dataset,
                                     const ImportOptions& options) {
  ImportOptions o = options;
  o.format = ImportFormat::kLandmarkMapGeoJson;
  return ParseGeoJsonMap(GeoJsonInput::Text(text), dataset, o);
}

StatusOr<ParsedMap> ParseMapDocument(std::string_view text, const std::string& dataset,
                                     const ImportOptions& options) {
  ImportFormat format = options.format;
  if (format == ImportFormat::kAuto) {
    const size_t i = FirstContent(text);
    if (i >= text.size()) return InvalidArgumentError(dataset + ": the file is empty");
    if (text[i] == '<') {
      format = ImportFormat::kOsmXml;  // ParseOsmXmlMap tells Lanelet2 apart.
    } else if (text[i] != '{') {
      return InvalidArgumentError(dataset + ": neither JSON nor XML: the file starts with '" +
                                  std::string(1, text[i]) + "'");
    }
  }
  switch (format) {
    case ImportFormat::kLanelet2Xml:
    case ImportFormat::kOsmXml: return ParseOsmXmlMap(text, dataset, options);
    case ImportFormat::kAuto:
    case ImportFormat::kOsmGeoJson:
    case ImportFormat::kLandmarkMapGeoJson: {
      ImportOptions o = options;
      o.format = format;
      return ParseGeoJsonMap(GeoJsonInput::Text(text), dataset, o);
    }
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
  ImportFormat format = options.format;
  if (format == ImportFormat::kAuto) {
    // XML or JSON from the first character; the GeoJSON kinds are told apart while streaming.
    std::ifstream in(path, std::ios::binary);
    if (!in) return NotFoundError("cannot open '" + path + "'");
    std::string head(64 * 1024, '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<size_t>(in.gcount()));
    const size_t i = FirstContent(head);
    if (i < head.size() && head[i] == '<') format = ImportFormat::kOsmXml;
  }
  ParsedMap parsed;
  if (format == ImportFormat::kOsmXml || format == ImportFormat::kLanelet2Xml) {
    RL_ASSIGN_OR_RETURN(parsed, ParseOsmXmlMap(XmlInput::File(path), path, options));
  } else {
    ImportOptions o = options;
    o.format = format;
    RL_ASSIGN_OR_RETURN(parsed, ParseGeoJsonMap(GeoJsonInput::File(path), path, o));
  }
  for (Landmark& l : parsed.landmarks) l.provenance.dataset = Basename(path);
  return WriteParsedMap(std::move(parsed), store, options, "mapctl import");
}

}  // namespace rl::mapdb
