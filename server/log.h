#pragma once

#include <mutex>
#include <string>
#include <string_view>

#include "common/status.h"

namespace rl::server {

enum class LogLevel { kDebug = 0, kInfo = 1, kWarning = 2, kError = 3, kOff = 4 };

// "debug", "info", "warning" (or "warn"), "error", "off".
StatusOr<LogLevel> ParseLogLevel(std::string_view name);
const char* LogLevelName(LogLevel level);

// Writes one line per message to a file descriptor (stderr by default):
//   2026-12-12T09:00:00.123Z INFO message
// Each line goes out in a single write(2), so lines from worker threads never interleave.
// Owned by main and handed to the server; tests point it at a file or turn it off.
class Logger {
 public:
  explicit Logger(LogLevel min_level = LogLevel::kInfo, int fd = 2)
      : min_level_(min_level), fd_(fd) {}

  bool Enabled(LogLevel level) const { return level >= min_level_ && min_level_ != LogLevel::kOff; }
  void Log(LogLevel level, std::string_view message) const;

 private:
  LogLevel min_level_;
  int fd_;
};

}  // namespace rl::server
