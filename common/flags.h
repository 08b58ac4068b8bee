#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"

namespace rl {

// Declarative command-line flags for every tool: `--name VALUE`, `--name=VALUE`, boolean
// `--name`, positional arguments, and `--help`/`-h`. Parse() validates once; the error names
// the flag and the text that was wrong.
class FlagParser {
 public:
  FlagParser(std::string program, std::string summary);

  void AddString(const std::string& name, std::string* out, const std::string& help,
                 bool required = false);
  void AddDouble(const std::string& name, double* out, const std::string& help,
                 bool required = false);
  void AddInt(const std::string& name, int64_t* out, const std::string& help,
              bool required = false);
  void AddBool(const std::string& name, bool* out, const std::string& help);
  void AddPositional(const std::string& name, std::string* out, const std::string& help,
                     bool required = true);

  // argv[0] is the program (or subcommand) name and is skipped. Sets *help_requested and
  // returns Ok when --help is given (the caller prints Usage() and exits 0).
  Status Parse(int argc, const char* const* argv, bool* help_requested);
  // Which flags were given on the command line (by name, without "--").
  bool WasSet(const std::string& name) const;
  std::string Usage() const;

 private:
  enum class Kind { kString, kDouble, kInt, kBool };
  struct Flag {
    std::string name;
    Kind kind;
    void* out;
    std::string help;
    bool required;
    std::string default_text;
    bool set = false;
  };
  struct Positional {
    std::string name;
    std::string* out;
    std::string help;
    bool required;
    bool set = false;
  };
  Flag* FindFlag(const std::string& name);
  Status Assign(Flag* flag, const std::string& text);

  std::string program_;
  std::string summary_;
  std::vector<Flag> flags_;
  std::vector<Positional> positionals_;
};

// Parses "a,b,c" into its non-empty, trimmed parts.
std::vector<std::string> SplitList(const std::string& text, char separator = ',');
// Parses a list of numbers such as "1.5,2,3" (bbox, poses); names `what` in the error.
StatusOr<std::vector<double>> ParseNumberList(const std::string& text, const std::string& what,
                                              size_t expected_count);

}  // namespace rl
