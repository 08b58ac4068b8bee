#include "tests/helpers/test_paths.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <vector>

namespace rl::testing {
namespace {

std::vector<std::string>& TempDirs() {
  static std::vector<std::string> dirs;
  return dirs;
}

void RemoveTempDirs() {
  if (std::getenv("RL_KEEP_TEMP") != nullptr) return;
  for (const auto& d : TempDirs()) {
    std::error_code ec;
    std::filesystem::remove_all(d, ec);
  }
}

}  // namespace

std::string SourceDir() { return RL_SOURCE_DIR; }
std::string BinaryDir() { return RL_BINARY_DIR; }

std::string SharedDataDir() {
  if (const char* env = std::getenv("RL_SHARED_DATA_DIR")) {
    if (std::filesystem::is_directory(env)) return env;
  }
  if (std::filesystem::is_directory(RL_SHARED_DATA_DIR)) {
    return std::filesystem::canonical(RL_SHARED_DATA_DIR).string();
  }
  return "";
}

std::string MakeTempDir(const std::string& prefix) {
  static std::once_flag once;
  // The list must be constructed before the atexit handler is registered, so that it is
  // destroyed after the handler ran (reverse order of registration).
  std::call_once(once, [] { TempDirs(); std::atexit(RemoveTempDirs); });
  std::string templ = (std::filesystem::temp_directory_path() / (prefix + "_XXXXXX")).string();
  char* made = mkdtemp(templ.data());
  if (made == nullptr) std::abort();
  TempDirs().push_back(made);
  return made;
}

std::string CommandOutput(const std::string& command) {
  std::string out;
  FILE* p = popen(command.c_str(), "r");
  if (p == nullptr) return out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) out.append(buf, n);
  pclose(p);
  return out;
}

}  // namespace rl::testing
