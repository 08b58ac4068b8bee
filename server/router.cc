#include "server/router.h"

#include <algorithm>

namespace rl::server {
namespace {

// "/a/b/c" -> {"a", "b", "c"}; "/" -> {}; "/a/" -> {"a", ""} (a trailing slash is a segment).
template <typename Out>
std::vector<Out> SplitPath(std::string_view path) {
  std::vector<Out> segments;
  if (!path.empty() && path.front() == '/') path.remove_prefix(1);
  if (path.empty()) return segments;
  size_t start = 0;
  while (true) {
    const size_t slash = path.find('/', start);
    if (slash == std::string_view::npos) {
      segments.emplace_back(path.substr(start));
      break;
    }
    segments.emplace_back(path.substr(start, slash - start));
    start = slash + 1;
  }
  return segments;
}

bool IsParam(const std::string& segment) {
  return segment.size() > 2 && segment.front() == '{' && segment.back() == '}';
}

}  // namespace

void Router::Add(std::string method, std::string pattern, Handler handler) {
  Entry entry;
  entry.method = std::move(method);
  entry.segments = SplitPath<std::string>(pattern);
  entry.pattern = std::move(pattern);
  entry.handler = std::move(handler);
  entries_.push_back(std::move(entry));
}

bool Router::MatchSegments(const std::vector<std::string>& pattern,
                           const std::vector<std::string_view>& path,
                           std::vector<std::pair<std::string, std::string>>* params) {
  if (pattern.size() != path.size()) return false;
  params->clear();
  for (size_t i = 0; i < pattern.size(); ++i) {
    if (IsParam(pattern[i])) {
      if (path[i].empty()) return false;
      params->emplace_back(pattern[i].substr(1, pattern[i].size() - 2), std::string(path[i]));
    } else if (pattern[i] != path[i]) {
      return false;
    }
  }
  return true;
}

Router::Result Router::Route(Request* request) const {
  const std::vector<std::string_view> path = SplitPath<std::string_view>(request->path);
  const std::string& method = request->method;
  Result result;
  std::vector<std::string> allowed;
  std::vector<std::pair<std::string, std::string>> params;
  for (const Entry& entry : entries_) {
    if (!MatchSegments(entry.segments, path, &params)) continue;
    const bool method_fits =
        entry.method == method || (method == "HEAD" && entry.method == "GET");
    if (method_fits) {
      request->path_params = std::move(params);
      result.outcome = Outcome::kMatched;
      result.handler = &entry.handler;
      result.route = entry.pattern;
      result.allow.clear();
      return result;
    }
    // Only the first pattern that matches the path names the route; its methods go into Allow.
    if (result.outcome == Outcome::kNotFound) {
      result.outcome = Outcome::kMethodNotAllowed;
      result.route = entry.pattern;
    }
    if (entry.pattern == result.route &&
        std::find(allowed.begin(), allowed.end(), entry.method) == allowed.end()) {
      allowed.push_back(entry.method);
      if (entry.method == "GET") allowed.push_back("HEAD");
    }
  }
  for (const std::string& m : allowed) {
    if (!result.allow.empty()) result.allow += ", ";
    result.allow += m;
  }
  return result;
}

std::vector<std::string> Router::Patterns() const {
  std::vector<std::string> patterns;
  for (const Entry& entry : entries_) {
    if (std::find(patterns.begin(), patterns.end(), entry.pattern) == patterns.end()) {
      patterns.push_back(entry.pattern);
    }
  }
  return patterns;
}

}  // namespace rl::server
