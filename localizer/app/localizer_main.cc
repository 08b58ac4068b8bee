// The `localizer` command: radar odometry, landmark features and graph-based localization of
// drive logs (../README.md). Subcommands are listed in commands.cc.

#include <cstring>
#include <iostream>
#include <string>

#include "localizer/app/commands.h"

namespace {

void PrintUsage(std::ostream& os) {
  os << "Usage: localizer COMMAND [flags]\n\n"
        "Radar-based localization against a landmark map, on drive logs (rl-drive/1).\n\n"
        "Commands:\n";
  for (const auto& c : rl::app::Commands()) {
    os << "  " << c.name << std::string(c.name.size() < 16 ? 16 - c.name.size() : 1, ' ')
       << c.summary << "\n";
  }
  os << "\nRun 'localizer COMMAND --help' for the flags of a command.\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0 ||
      std::strcmp(argv[1], "help") == 0) {
    PrintUsage(argc < 2 ? std::cerr : std::cout);
    return argc < 2 ? 2 : 0;
  }
  const std::string name = argv[1];
  for (const auto& c : rl::app::Commands()) {
    if (c.name == name) return c.run(argc - 1, argv + 1);
  }
  std::cerr << "localizer: unknown command '" << name << "'\n\n";
  PrintUsage(std::cerr);
  return 2;
}
