#pragma once

#include <optional>
#include <string>

#include "common/flags.h"

namespace rl::app {

// Parses the flags of a subcommand. Returns nullopt when the command should go on; otherwise
// the exit code to return: 0 after printing the usage for --help (stdout), 2 after printing
// the error and the usage (stderr). `command` prefixes the error ("localizer run").
std::optional<int> ParseCommandFlags(FlagParser& flags, const std::string& command, int argc,
                                     const char* const* argv);

}  // namespace rl::app
