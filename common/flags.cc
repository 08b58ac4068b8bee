#include "common/flags.h"

#include <charconv>
#include <cmath>
#include <sstream>

namespace rl {
namespace {

bool ParseDouble(const std::string& text, double* out) {
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (begin != end && *begin == '+') ++begin;
  const auto res = std::from_chars(begin, end, *out);
  return res.ec == std::errc() && res.ptr == end && std::isfinite(*out);
}

bool ParseInt(const std::string& text, int64_t* out) {
  const auto res = std::from_chars(text.data(), text.data() + text.size(), *out);
  return res.ec == std::errc() && res.ptr == text.data() + text.size();
}

std::string FormatDefault(double d) {
  std::ostringstream os;
  os << d;
  return os.str();
}

}  // namespace

FlagParser::FlagParser(std::string program, std::string summary)
    : program_(std::move(program)), summary_(std::move(summary)) {}

void FlagParser::AddString(const std::string& name, std::string* out, const std::string& help,
                           bool required) {
  flags_.push_back({name, Kind::kString, out, help, required, *out});
}
void FlagParser::AddDouble(const std::string& name, double* out, const std::string& help,
                           bool required) {
  flags_.push_back({name, Kind::kDouble, out, help, required, FormatDefault(*out)});
}
void FlagParser::AddInt(const std::string& name, int64_t* out, const std::string& help,
                        bool required) {
  flags_.push_back({name, Kind::kInt, out, help, required, std::to_string(*out)});
}
void FlagParser::AddBool(const std::string& name, bool* out, const std::string& help) {
  flags_.push_back({name, Kind::kBool, out, help, false, *out ? "true" : "false"});
}
void FlagParser::AddPositional(const std::string& name, std::string* out, const std::string& help,
                               bool required) {
  positionals_.push_back({name, out, help, required});
}

FlagParser::Flag* FlagParser::FindFlag(const std::string& name) {
  for (auto& f : flags_) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

bool FlagParser::WasSet(const std::string& name) const {
  for (const auto& f : flags_) {
    if (f.name == name) return f.set;
  }
  for (const auto& p : positionals_) {
    if (p.name == name) return p.set;
  }
  return false;
}

Status FlagParser::Assign(Flag* flag, const std::string& text) {
  switch (flag->kind) {
    case Kind::kString:
      *static_cast<std::string*>(flag->out) = text;
      break;
    case Kind::kDouble:
      if (!ParseDouble(text, static_cast<double*>(flag->out))) {
        return InvalidArgumentError("--" + flag->name + ": '" + text + "' is not a finite number");
      }
      break;
    case Kind::kInt:
      if (!ParseInt(text, static_cast<int64_t*>(flag->out))) {
        return InvalidArgumentError("--" + flag->name + ": '" + text + "' is not an integer");
      }
      break;
    case Kind::kBool:
      if (text == "true" || text == "1" || text == "yes") {
        *static_cast<bool*>(flag->out) = true;
      } else if (text == "false" || text == "0" || text == "no") {
        *static_cast<bool*>(flag->out) = false;
      } else {
        return InvalidArgumentError("--" + flag->name + ": '" + text + "' is not true/false");
      }
      break;
  }
  flag->set = true;
  return Status::Ok();
}

Status FlagParser::Parse(int argc, const char* const* argv, bool* help_requested) {
  *help_requested = false;
  size_t next_positional = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      *help_requested = true;
      return Status::Ok();
    }
    if (arg.size() > 2 && arg.compare(0, 2, "--") == 0) {
      std::string name = arg.substr(2);
      std::string value;
      bool has_value = false;
      const size_t eq = name.find('=');
      if (eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
        has_value = true;
      }
      Flag* flag = FindFlag(name);
      if (flag == nullptr) {
        return InvalidArgumentError("unknown flag --" + name + " (see " + program_ + " --help)");
      }
      if (flag->kind == Kind::kBool && !has_value) {
        *static_cast<bool*>(flag->out) = true;
        flag->set = true;
        continue;
      }
      if (!has_value) {
        if (i + 1 >= argc) return InvalidArgumentError("--" + name + " needs a value");
        value = argv[++i];
      }
      RL_RETURN_IF_ERROR(Assign(flag, value));
      continue;
    }
    if (next_positional >= positionals_.size()) {
      return InvalidArgumentError("unexpected argument '" + arg + "' (see " + program_ +
                                  " --help)");
    }
    *positionals_[next_positional].out = arg;
    positionals_[next_positional].set = true;
    ++next_positional;
  }
  for (const auto& f : flags_) {
    if (f.required && !f.set) return InvalidArgumentError("missing required flag --" + f.name);
  }
  for (const auto& p : positionals_) {
    if (p.required && !p.set) return InvalidArgumentError("missing argument " + p.name);
  }
  return Status::Ok();
}

std::string FlagParser::Usage() const {
  std::ostringstream os;
  os << "Usage: " << program_;
  for (const auto& f : flags_) {
    if (f.required) os << " --" << f.name << (f.kind == Kind::kBool ? "" : " VALUE");
  }
  if (!flags_.empty()) os << " [flags]";
  for (const auto& p : positionals_) os << (p.required ? " " : " [") << p.name << (p.required ? "" : "]");
  os << "\n\n" << summary_ << "\n";
  if (!positionals_.empty()) {
    os << "\nArguments:\n";
    for (const auto& p : positionals_) os << "  " << p.name << "\n      " << p.help << "\n";
  }
  if (!flags_.empty()) {
    os << "\nFlags:\n";
    for (const auto& f : flags_) {
      os << "  --" << f.name;
      if (f.kind != Kind::kBool) os << " VALUE";
      os << "\n      " << f.help;
      if (f.required) {
        os << " (required)";
      } else if (!f.default_text.empty()) {
        os << " (default: " << f.default_text << ")";
      }
      os << "\n";
    }
    os << "  --help\n      Print this help and exit.\n";
  }
  return os.str();
}

std::vector<std::string> SplitList(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string current;
  auto flush = [&] {
    const size_t b = current.find_first_not_of(" \t");
    const size_t e = current.find_last_not_of(" \t");
    if (b != std::string::npos) parts.push_back(current.substr(b, e - b + 1));
    current.clear();
  };
  for (char c : text) {
    if (c == separator) {
      flush();
    } else {
      current.push_back(c);
    }
  }
  flush();
  return parts;
}

StatusOr<std::vector<double>> ParseNumberList(const std::string& text, const std::string& what,
                                              size_t expected_count) {
  std::vector<double> values;
  for (const auto& part : SplitList(text)) {
    double d = 0.0;
    if (!ParseDouble(part, &d)) {
      return InvalidArgumentError(what + ": '" + part + "' is not a finite number");
    }
    values.push_back(d);
  }
  if (expected_count > 0 && values.size() != expected_count) {
    return InvalidArgumentError(what + ": expected " + std::to_string(expected_count) +
                                " comma-separated numbers, got " + std::to_string(values.size()));
  }
  return values;
}

}  // namespace rl
