#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "server/http_types.h"

namespace rl::server {

using Handler = std::function<Response(const Request&)>;

// Maps (method, path) to a handler. Patterns are literal segments and `{name}` segments that
// match one non-empty path segment: "/api/v1/tiles/{id}/changes". The router only decides; the
// caller turns kNotFound / kMethodNotAllowed into error responses in the requested format.
// HEAD is answered by a GET route (the adapter drops the body).
class Router {
 public:
  enum class Outcome { kMatched, kNotFound, kMethodNotAllowed };

  struct Result {
    Outcome outcome = Outcome::kNotFound;
    const Handler* handler = nullptr;  // Set when kMatched.
    // The matched route's pattern: a bounded label set for metrics. "unmatched" for kNotFound.
    std::string route = "unmatched";
    std::string allow;  // For kMethodNotAllowed: the Allow header value, "GET, HEAD".
  };

  // Registers a route. The same pattern may be added for several methods.
  void Add(std::string method, std::string pattern, Handler handler);

  // Finds the route of `request` and fills request->path_params on a match.
  Result Route(Request* request) const;

  // Every registered pattern, in registration order, without duplicates.
  std::vector<std::string> Patterns() const;

 private:
  struct Entry {
    std::string method;
    std::string pattern;
    std::vector<std::string> segments;
    Handler handler;
  };
  static bool MatchSegments(const std::vector<std::string>& pattern,
                            const std::vector<std::string_view>& path,
                            std::vector<std::pair<std::string, std::string>>* params);

  std::vector<Entry> entries_;
};

}  // namespace rl::server
