#pragma once

#include <string>
#include <vector>

namespace rl::app {

// One subcommand of the `localizer` tool. `run` gets argv with argv[0] = the subcommand name.
struct Command {
  std::string name;
  std::string summary;
  int (*run)(int argc, const char* const* argv);
};

// The table of subcommands (commands.cc).
const std::vector<Command>& Commands();

// Subcommand entry points, one file each (cmd_<name>.cc).
int RunValidateDriveCommand(int argc, const char* const* argv);
int RunOdometryCommand(int argc, const char* const* argv);
int RunCalibrateCommand(int argc, const char* const* argv);
int RunEvalOdometryCommand(int argc, const char* const* argv);
int RunFeaturesCommand(int argc, const char* const* argv);
int RunEvalFeaturesCommand(int argc, const char* const* argv);
int RunRunCommand(int argc, const char* const* argv);
int RunEvalCommand(int argc, const char* const* argv);

}  // namespace rl::app
