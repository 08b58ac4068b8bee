// mapctl: import, export and inspect the landmark map store.

#include <cstdio>
#include <cstring>
#include <string>

#include "mapdb/tools/mapctl_commands.h"

namespace rl::mapdb::tools {

const std::vector<Command>& Commands() {
  static const std::vector<Command> kCommands = {
      {"import", "import an OSM GeoJSON, Lanelet2/OSM XML or drive-log map file", RunImportCommand},
      {"export", "write landmarks as drive-log map GeoJSON", RunExportCommand},
      {"stats", "print revision, counts per class, tiles and size of a map", RunStatsCommand},
      {"migrate", "create a map or bring it to the current schema version", RunMigrateCommand},
      {"bench-scale", "import and query synthetic maps of growing size; print a table",
       RunBenchScaleCommand},
      {"merge", "merge stored fleet observations into change proposals", RunMergeCommand},
  };
  return kCommands;
}

bool ParseFlags(FlagParser* flags, int argc, const char* const* argv, int* exit_code) {
  bool help = false;
  const Status st = flags->Parse(argc, argv, &help);
  if (help) {
    std::fputs(flags->Usage().c_str(), stdout);
    *exit_code = 0;
    return false;
  }
  if (!st.ok()) {
    std::fprintf(stderr, "error: %s\n\n%s", st.message().c_str(), flags->Usage().c_str());
    *exit_code = 2;
    return false;
  }
  return true;
}

namespace {

void PrintUsage(FILE* out) {
  std::fprintf(out,
               "mapctl: manage the landmark map store (SQLite).\n\n"
               "usage: mapctl <command> [flags]   (mapctl <command> --help for its flags)\n\n"
               "commands:\n");
  for (const Command& c : Commands()) std::fprintf(out, "  %-12s %s\n", c.name.c_str(), c.summary.c_str());
}

}  // namespace
}  // namespace rl::mapdb::tools

int main(int argc, char** argv) {
  using rl::mapdb::tools::Commands;
  if (argc < 2) {
    rl::mapdb::tools::PrintUsage(stderr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    rl::mapdb::tools::PrintUsage(stdout);
    return 0;
  }
  for (const auto& c : Commands()) {
    if (c.name == name) return c.run(argc - 1, argv + 1);
  }
  std::fprintf(stderr, "mapctl: unknown command '%s'\n\n", name.c_str());
  rl::mapdb::tools::PrintUsage(stderr);
  return 2;
}
