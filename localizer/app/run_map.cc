#include "localizer/app/run_map.h"

#include <fstream>
#include <sstream>

#include "mapdb/export_geojson.h"
#include "mapdb/sqlite_map_store.h"

namespace rl::app {
namespace {

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

StatusOr<RunMap> LoadRunMap(const std::string& path, const Projection& projection) {
  RunMap out;
  out.source = path;
  LandmarkMap map;
  if (EndsWith(path, ".sqlite") || EndsWith(path, ".db")) {
    mapdb::MapStoreOptions options;
    options.read_only = true;
    auto store = mapdb::SqliteMapStore::Open(path, options);
    if (!store.ok()) return store.status().WithContext(path);
    mapdb::LandmarkQuery query;
    query.bbox = mapdb::GeoBox{-180.0, -90.0, 180.0, 90.0};
    query.max_results = 10000000;
    auto list = (*store)->QueryLandmarks(query);
    if (!list.ok()) return list.status().WithContext(path);
    map = mapdb::ToLandmarkMap(list->landmarks);
  } else {
    std::ifstream f(path);
    if (!f) return NotFoundError(path + ": cannot open the map");
    std::stringstream ss;
    ss << f.rdbuf();
    std::vector<SkippedFeature> skipped;
    auto parsed = ParseLandmarkMapGeoJson(ss.str(), &skipped);
    if (!parsed.ok()) return parsed.status().WithContext(path);
    map = std::move(*parsed);
    out.skipped = static_cast<int>(skipped.size());
  }
  RL_ASSIGN_OR_RETURN(out.landmarks, ToLocalFrame(map, projection));
  return out;
}

}  // namespace rl::app
