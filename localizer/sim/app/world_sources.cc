#include "localizer/sim/app/world_sources.h"

#include <filesystem>

#include "common/json.h"
#include "localizer/io/drive_info_io.h"
#include "localizer/sim/world_lanelet.h"
#include "localizer/sim/world_osm.h"
#include "localizer/sim/world_terminal.h"

namespace rl::sim {

std::string DefaultWorldSource(const std::string& scenario) {
  auto first_existing = [](std::initializer_list<std::string> paths) {
    for (const auto& p : paths) {
      if (std::filesystem::exists(p)) return p;
    }
    return *paths.begin();
  };
  if (scenario == "city") {
    return first_existing({std::string(RL_SIM_DATA_DIR) + "/hamburg_1km2_world.geojson",
                           std::string(RL_SHARED_DATA_DIR) + "/osm_hamburg/hamburg_city_1km2.geojson"});
  }
  if (scenario == "karlsruhe") {
    return first_existing({std::string(RL_SIM_DATA_DIR) + "/karlsruhe_lanelet2_excerpt.osm",
                           std::string(RL_SHARED_DATA_DIR) + "/lanelet2_mapping_example/mapping_example.osm"});
  }
  return "";
}

StatusOr<World> LoadWorld(const std::string& scenario, const std::string& source, uint64_t seed,
                          std::string* used_source) {
  if (scenario == "terminal") {
    *used_source = "procedural";
    TerminalWorldOptions options;
    options.seed = seed;
    return BuildTerminalWorld(options);
  }
  if (scenario != "city" && scenario != "karlsruhe") {
    return InvalidArgumentError("--scenario: unknown scenario '" + scenario + "' (city, terminal, karlsruhe)");
  }
  const std::string path = source.empty() ? DefaultWorldSource(scenario) : source;
  *used_source = path;
  if (!std::filesystem::exists(path)) {
    return NotFoundError("world file '" + path + "' of scenario '" + scenario +
                         "' does not exist; name the " +
                         (scenario == "city" ? "OSM GeoJSON (e.g. shared/data/osm_hamburg/hamburg_city_1km2.geojson)"
                                             : "Lanelet2 OSM file (e.g. shared/data/lanelet2_mapping_example/mapping_example.osm)") +
                         " with --map FILE");
  }
  RL_ASSIGN_OR_RETURN(const std::string text, io::ReadTextFile(path));
  if (scenario == "city") {
    auto doc = json::Parse(text);
    if (!doc.ok()) return doc.status().WithContext(path);
    auto origin = OsmBoundingBoxCentre(*doc);
    if (!origin.ok()) return origin.status().WithContext(path);
    CityWorldOptions options;
    options.seed = seed;
    auto world = BuildCityWorld(*doc, *origin, options);
    if (!world.ok()) return world.status().WithContext(path);
    return world;
  }
  LaneletWorldOptions options;
  options.seed = seed;
  auto world = BuildLaneletWorld(text, options);
  if (!world.ok()) return world.status().WithContext(path);
  return world;
}

}  // namespace rl::sim
