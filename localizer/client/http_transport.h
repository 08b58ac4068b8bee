#pragma once

#include <map>
#include <memory>
#include <string>

#include "common/status.h"

namespace rl::client {

struct HttpResponse {
  int status = 0;
  std::map<std::string, std::string> headers;  // Lower-case names.
  std::string body;

  std::string Header(const std::string& lower_name) const {
    const auto it = headers.find(lower_name);
    return it == headers.end() ? std::string() : it->second;
  }
};

struct HttpTransportOptions {
  double connect_timeout_s = 1.0;  // A server that does not answer costs at most this plus
  double read_timeout_s = 2.0;     // the read timeout per request, never a hang.
  std::string bearer_token;        // Sent as "Authorization: Bearer <token>" when not empty.
  Status Validate() const;
};

// A blocking HTTP/1.1 client for one server ("http://host:port"). The only file of the
// vehicle side that includes httplib. Thread-compatible: one instance per thread.
class HttpTransport {
 public:
  static StatusOr<std::unique_ptr<HttpTransport>> Create(const std::string& base_url,
                                                         const HttpTransportOptions& options);
  ~HttpTransport();

  // A transport failure (refused, timeout, reset) is kUnavailable naming the request; an
  // HTTP status of any value is a successful exchange, returned in HttpResponse.
  StatusOr<HttpResponse> Get(const std::string& path_and_query,
                             const std::map<std::string, std::string>& headers = {});
  StatusOr<HttpResponse> Post(const std::string& path, const std::string& body,
                              const std::string& content_type,
                              const std::map<std::string, std::string>& headers = {});

  const std::string& base_url() const { return base_url_; }

 private:
  struct Impl;
  HttpTransport(std::string base_url, std::unique_ptr<Impl> impl);
  std::string base_url_;
  std::unique_ptr<Impl> impl_;
};

// Splits "http://host:port[/]" into host and port; only plain http is supported.
Status ParseHttpUrl(const std::string& url, std::string* host, int* port);

}  // namespace rl::client
