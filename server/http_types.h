#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace rl::server {

// An HTTP request as the handlers see it: no sockets, no library types. The adapter
// (server/http_server.cc) fills it from the wire; tests build it by hand.
struct Request {
  std::string method = "GET";  // Upper case, as sent.
  std::string path;            // Decoded path without the query string, e.g. "/api/v1/tiles/42".
  // Decoded query parameters in the order sent; a repeated key appears more than once.
  std::vector<std::pair<std::string, std::string>> query;
  // Header fields; names are compared case-insensitively.
  std::vector<std::pair<std::string, std::string>> headers;
  std::string body;
  std::string remote_addr;  // The client's address, for the access log; empty in tests.
  // Values of the `{name}` segments of the matched route, filled in by the Router.
  std::vector<std::pair<std::string, std::string>> path_params;

  // The first value of a query parameter, or nullptr when absent.
  const std::string* Query(std::string_view key) const;
  // The first value of a header (case-insensitive name), or nullptr when absent.
  const std::string* Header(std::string_view name) const;
  // The value of a `{name}` path segment, or nullptr when the route has none of that name.
  const std::string* PathParam(std::string_view name) const;
};

// An HTTP response built by a handler.
struct Response {
  int status = 200;
  std::string content_type = "text/plain; charset=utf-8";
  std::string body;
  // Further header fields (ETag, Cache-Control, Allow, ...); Content-Type and Content-Length are
  // written by the adapter.
  std::vector<std::pair<std::string, std::string>> headers;

  const std::string* Header(std::string_view name) const;
  void SetHeader(std::string name, std::string value);
};

// Case-insensitive ASCII comparison of header names.
bool HeaderNameEquals(std::string_view a, std::string_view b);

// The standard reason phrase of a status code ("Not Found"), "" when unknown.
const char* StatusReason(int status);

}  // namespace rl::server
