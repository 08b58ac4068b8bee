#include "localizer/app/command_flags.h"

#include <iostream>

namespace rl::app {

std::optional<int> ParseCommandFlags(FlagParser& flags, const std::string& command, int argc,
                                     const char* const* argv) {
  bool help = false;
  const Status parsed = flags.Parse(argc, argv, &help);
  if (help) {
    std::cout << flags.Usage();
    return 0;
  }
  if (!parsed.ok()) {
    std::cerr << command << ": " << parsed.message() << "\n\n" << flags.Usage();
    return 2;
  }
  return std::nullopt;
}

}  // namespace rl::app
