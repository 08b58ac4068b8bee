#include "server/auth.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "server/responses.h"

namespace rl::server {
namespace {

bool ConstantTimeEquals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    diff |= static_cast<unsigned char>(a[i]) ^ static_cast<unsigned char>(b[i]);
  }
  return diff == 0;
}

}  // namespace

const char* RoleName(Role role) { return role == Role::kVehicle ? "vehicle" : "operator"; }

StatusOr<TokenStore> TokenStore::Load(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFoundError("cannot read token file '" + path + "'");
  std::stringstream text;
  text << in.rdbuf();
  return Parse(text.str(), path);
}

StatusOr<TokenStore> TokenStore::Parse(std::string_view text, const std::string& source) {
  TokenStore store;
  std::istringstream lines{std::string(text)};
  std::string line;
  int number = 0;
  while (std::getline(lines, line)) {
    ++number;
    const std::string where = source + ":" + std::to_string(number);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    std::string token, role, name, extra;
    fields >> token >> role >> name;
    if (name.empty()) {
      return InvalidArgumentError(where + ": expected '<token> <role> <name>'");
    }
    if (fields >> extra) return InvalidArgumentError(where + ": more than 3 fields");
    if (token.size() < 16 || token.size() > 256) {
      return InvalidArgumentError(where + ": a token must have 16..256 characters");
    }
    for (char c : token) {
      if (c < 0x21 || c > 0x7e) {
        return InvalidArgumentError(where + ": a token holds only printable ASCII");
      }
    }
    Entry entry;
    entry.token = token;
    entry.principal.name = name;
    if (role == "vehicle") {
      entry.principal.role = Role::kVehicle;
    } else if (role == "operator") {
      entry.principal.role = Role::kOperator;
    } else {
      return InvalidArgumentError(where + ": role '" + role + "' is not vehicle or operator");
    }
    for (const Entry& e : store.entries_) {
      if (e.token == token) return InvalidArgumentError(where + ": the token repeats");
    }
    store.entries_.push_back(std::move(entry));
  }
  return store;
}

StatusOr<Principal> TokenStore::Authenticate(const Request& request, Role role,
                                             int* http_status) const {
  *http_status = 401;
  const std::string* header = request.Header("Authorization");
  if (header == nullptr) {
    return PermissionDeniedError(std::string("this endpoint needs an ") + RoleName(role) +
                                 " token: 'Authorization: Bearer <token>'");
  }
  constexpr std::string_view kBearer = "Bearer ";
  if (header->size() <= kBearer.size() || header->compare(0, kBearer.size(), kBearer) != 0) {
    return PermissionDeniedError("Authorization header is not 'Bearer <token>'");
  }
  const std::string_view token = std::string_view(*header).substr(kBearer.size());
  const Entry* found = nullptr;
  for (const Entry& e : entries_) {
    if (ConstantTimeEquals(e.token, token)) found = &e;
  }
  if (found == nullptr) return PermissionDeniedError("unknown token");
  if (found->principal.role != role) {
    *http_status = 403;
    return PermissionDeniedError(std::string("the token of '") + found->principal.name +
                                 "' has role " + RoleName(found->principal.role) +
                                 "; this endpoint needs role " + RoleName(role));
  }
  *http_status = 200;
  return found->principal;
}

Response AuthErrorResponse(const Status& status, int http_status, const Request& request) {
  Response r = ErrorResponse(status, ErrorFormatFor(request), "Authorization", http_status);
  if (http_status == 401) r.SetHeader("WWW-Authenticate", "Bearer realm=\"mapserver\"");
  return r;
}

bool RateLimiter::Allow(const std::string& key, double* retry_after_s) {
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> lock(mu_);
  auto [it, inserted] = buckets_.try_emplace(key);
  Bucket& b = it->second;
  if (inserted) {
    b.tokens = burst_;
  } else {
    const double dt_s = std::chrono::duration<double>(now - b.last).count();
    b.tokens = std::min(burst_, b.tokens + dt_s * rate_per_s_);
  }
  b.last = now;
  if (b.tokens >= 1.0) {
    b.tokens -= 1.0;
    return true;
  }
  *retry_after_s = (1.0 - b.tokens) / rate_per_s_;
  return false;
}

}  // namespace rl::server
