#pragma once

#include <string>
#include <vector>

#include "common/flags.h"

namespace rl::mapdb::tools {

using ::rl::FlagParser;

// One subcommand of `mapctl`. `run` gets argv with argv[0] = the subcommand name.
struct Command {
  std::string name;
  std::string summary;
  int (*run)(int argc, const char* const* argv);
};

const std::vector<Command>& Commands();

int RunImportCommand(int argc, const char* const* argv);
int RunExportCommand(int argc, const char* const* argv);
int RunStatsCommand(int argc, const char* const* argv);
int RunMigrateCommand(int argc, const char* const* argv);
int RunBenchScaleCommand(int argc, const char* const* argv);
int RunMergeCommand(int argc, const char* const* argv);

// Parses the flags of a subcommand: false when the command should not run, with *exit_code set
// (0 after --help, 2 after a bad flag; both print the usage).
bool ParseFlags(FlagParser* flags, int argc, const char* const* argv, int* exit_code);

}  // namespace rl::mapdb::tools
