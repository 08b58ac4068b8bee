#pragma once

// Subcommands of `drivesim`, one file each.

namespace rl::sim {

// drivesim [generate] --scenario ... --out DIR: simulates one drive (generate_command.cc).
int RunGenerateCommand(int argc, const char* const* argv);
// drivesim make-world --osm FILE --out FILE: derives the bundled world excerpts (make_world_command.cc).
int RunMakeWorldCommand(int argc, const char* const* argv);
// drivesim compare --sim DIR --real DIR...: realism statistics side by side (compare_command.cc).
int RunCompareCommand(int argc, const char* const* argv);

}  // namespace rl::sim
