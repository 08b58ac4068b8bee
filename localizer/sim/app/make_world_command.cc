// drivesim make-world: derives the compact world excerpts that ship in localizer/sim/data from
// the full sources (reproducible: same input, same bytes).
//   drivesim make-world --osm ../shared/data/osm_hamburg/hamburg_city_1km2.geojson
//       --out localizer/sim/data/hamburg_1km2_world.geojson
//   drivesim make-world --lanelet ../shared/data/lanelet2_mapping_example/mapping_example.osm
//       --out localizer/sim/data/karlsruhe_lanelet2_excerpt.osm

#include <iostream>
#include <string>

#include "common/flags.h"
#include "common/json.h"
#include "localizer/io/drive_info_io.h"
#include "localizer/sim/app/commands.h"
#include "localizer/sim/world_lanelet.h"
#include "localizer/sim/world_osm.h"

namespace rl::sim {

int RunMakeWorldCommand(int argc, const char* const* argv) {
  std::string osm, lanelet, out, source;
  FlagParser flags("drivesim make-world",
                   "Derives a compact world excerpt: from an OSM GeoJSON (--osm) the features the city world uses "
                   "with their class tags and 1 cm coordinates, plus the ODbL attribution; from a Lanelet2 OSM XML "
                   "(--lanelet) the nodes, ways and lanelets the Karlsruhe world uses.");
  flags.AddString("osm", &osm, "OSM GeoJSON FeatureCollection (e.g. hamburg_city_1km2.geojson)");
  flags.AddString("lanelet", &lanelet, "Lanelet2 OSM XML (e.g. mapping_example.osm)");
  flags.AddString("out", &out, "output file", true);
  flags.AddString("source", &source, "source description written into the excerpt (default: the input's file name)");
  bool help = false;
  if (Status s = flags.Parse(argc, argv, &help); !s.ok()) {
    std::cerr << "drivesim make-world: " << s.message() << "\n\n" << flags.Usage();
    return 2;
  }
  if (help) {
    std::cout << flags.Usage();
    return 0;
  }
  if (osm.empty() == lanelet.empty()) {
    std::cerr << "drivesim make-world: give exactly one of --osm and --lanelet\n";
    return 2;
  }
  const std::string input = osm.empty() ? lanelet : osm;
  if (source.empty()) source = input.substr(input.find_last_of('/') + 1);
  auto text = io::ReadTextFile(input);
  if (!text.ok()) {
    std::cerr << "drivesim make-world: " << text.status().message() << "\n";
    return 1;
  }
  std::string result;
  if (!osm.empty()) {
    auto doc = json::Parse(*text);
    if (!doc.ok()) {
      std::cerr << "drivesim make-world: " << input << ": " << doc.status().message() << "\n";
      return 1;
    }
    if (doc->Find("features") == nullptr || !doc->Find("features")->is_array()) {
      std::cerr << "drivesim make-world: " << input << ": not a GeoJSON FeatureCollection\n";
      return 1;
    }
    size_t kept = 0;
    const json::Value excerpt = MakeCityWorldExcerpt(*doc, source, &kept);
    // One feature per line: small diffs, and still a plain GeoJSON file.
    result = "{\"type\":\"FeatureCollection\",\n";
    for (const char* k : {"attribution", "source", "conversion"}) {
      result += "\"" + std::string(k) + "\":" + json::Serialize(*excerpt.Find(k)) + ",\n";
    }
    result += "\"features\":[\n";
    const auto& features = excerpt.Find("features")->as_array();
    for (size_t i = 0; i < features.size(); ++i) {
      result += json::Serialize(features[i]) + (i + 1 < features.size() ? ",\n" : "\n");
    }
    result += "]}\n";
    std::cerr << "drivesim make-world: kept " << kept << " of " << doc->Find("features")->size() << " features\n";
  } else {
    auto excerpt = MakeLaneletExcerpt(*text, source);
    if (!excerpt.ok()) {
      std::cerr << "drivesim make-world: " << input << ": " << excerpt.status().message() << "\n";
      return 1;
    }
    result = *excerpt;
  }
  if (Status s = io::WriteTextFile(out, result); !s.ok()) {
    std::cerr << "drivesim make-world: " << s.message() << "\n";
    return 1;
  }
  std::cerr << "drivesim make-world: wrote " << out << " (" << result.size() << " bytes)\n";
  return 0;
}

}  // namespace rl::sim
