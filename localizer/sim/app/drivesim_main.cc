// The `drivesim` command: simulated drive logs (rl-drive/1) for the city, container-terminal and
// Karlsruhe scenarios, for a car or a truck (localizer/sim/README.md).
//
//   drivesim --scenario city --vehicle car --seed 1 --duration 120 --out /tmp/drive
//   drivesim make-world --osm hamburg_city_1km2.geojson --out hamburg_1km2_world.geojson
//   drivesim compare --sim /tmp/drive --real radarscenes_seq105 radarscenes_seq108

#include <cstring>
#include <iostream>
#include <string>

#include "localizer/sim/app/commands.h"

int main(int argc, char** argv) {
  if (argc >= 2) {
    const std::string first = argv[1];
    if (first == "make-world") return rl::sim::RunMakeWorldCommand(argc - 1, argv + 1);
    if (first == "compare") return rl::sim::RunCompareCommand(argc - 1, argv + 1);
    if (first == "generate") return rl::sim::RunGenerateCommand(argc - 1, argv + 1);
    if (first.rfind("-", 0) != 0) {
      std::cerr << "drivesim: unknown command '" << first
                << "' (generate, make-world, compare; or flags for generate; see --help)\n";
      return 2;
    }
  }
  return rl::sim::RunGenerateCommand(argc, argv);
}
