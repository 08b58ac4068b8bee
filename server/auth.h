#pragma once

#include <chrono>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"
#include "server/http_types.h"

namespace rl::server {

// Who may call the fleet endpoints. A vehicle uploads observations; an operator reviews changes.
enum class Role { kVehicle, kOperator };
const char* RoleName(Role role);

struct Principal {
  std::string name;  // For the audit log: "alice", "vehicle-17".
  Role role = Role::kVehicle;
};

// Bearer tokens from a file (mapserver --tokens FILE). One token per line:
//
//   # comment
//   <token> <role> <name>
//
// token: 16..256 printable ASCII characters without spaces; role: vehicle | operator; name:
// what the audit log records (no spaces). Blank lines and lines starting with '#' are skipped.
// A repeated token, an unknown role or a short token is an error naming the file and line.
// Tokens are compared in constant time.
class TokenStore {
 public:
  static StatusOr<TokenStore> Load(const std::string& path);
  static StatusOr<TokenStore> Parse(std::string_view text, const std::string& source);

  // The principal of `Authorization: Bearer <token>`. 401 (Unauthenticated) without a header or
  // with an unknown token, 403 when the token's role is not `role`. The Status code is
  // kPermissionDenied for both; `*http_status` tells which.
  StatusOr<Principal> Authenticate(const Request& request, Role role, int* http_status) const;

  size_t size() const { return entries_.size(); }

 private:
  struct Entry {
    std::string token;
    Principal principal;
  };
  std::vector<Entry> entries_;
};

// The answer to a failed Authenticate: 401 with `WWW-Authenticate: Bearer` or 403, and an
// Error body that says why.
Response AuthErrorResponse(const Status& status, int http_status, const Request& request);

// A token bucket per principal: `rate_per_s` requests per second on average, bursts of `burst`.
// Thread-safe.
class RateLimiter {
 public:
  RateLimiter(double rate_per_s, double burst) : rate_per_s_(rate_per_s), burst_(burst) {}
  // True when `key` may make a request now; otherwise false and *retry_after_s says when.
  bool Allow(const std::string& key, double* retry_after_s);

 private:
  struct Bucket {
    double tokens = 0;
    std::chrono::steady_clock::time_point last;
  };
  const double rate_per_s_;
  const double burst_;
  std::mutex mu_;
  std::map<std::string, Bucket> buckets_;
};

}  // namespace rl::server
