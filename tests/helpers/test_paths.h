#pragma once

#include <string>

namespace rl::testing {

// The repository root (compiled in).
std::string SourceDir();
// The build folder (binaries are in BinaryDir() + "/bin").
std::string BinaryDir();
// The third-party data folder (../shared/data); empty if it is not there.
std::string SharedDataDir();
// A fresh, empty temporary folder, removed when the process exits.
std::string MakeTempDir(const std::string& prefix = "rl_test");
// What a shell command writes to stdout (empty if it cannot be started).
std::string CommandOutput(const std::string& command);

}  // namespace rl::testing

// Skips the current test when the shared data folder is absent (a user's clone).
#define RL_REQUIRE_SHARED_DATA()                                              \
  do {                                                                        \
    if (::rl::testing::SharedDataDir().empty()) {                             \
      GTEST_SKIP() << "../shared/data not present; test needs real data";     \
    }                                                                         \
  } while (0)
