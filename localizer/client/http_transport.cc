#include "localizer/client/http_transport.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>

#include <httplib.h>

namespace rl::client {

struct HttpTransport::Impl {
  std::unique_ptr<httplib::Client> client;
  HttpTransportOptions options;
};

Status HttpTransportOptions::Validate() const {
  if (!(connect_timeout_s > 0.0) || !(read_timeout_s > 0.0) || !std::isfinite(connect_timeout_s) ||
      !std::isfinite(read_timeout_s)) {
    return InvalidArgumentError("HTTP timeouts must be positive seconds");
  }
  return Status::Ok();
}

Status ParseHttpUrl(const std::string& url, std::string* host, int* port) {
  const std::string prefix = "http://";
  if (url.compare(0, prefix.size(), prefix) != 0) {
    return InvalidArgumentError("map URL '" + url + "' must start with http://");
  }
  std::string rest = url.substr(prefix.size());
  while (!rest.empty() && rest.back() == '/') rest.pop_back();
  if (rest.find('/') != std::string::npos) {
    return InvalidArgumentError("map URL '" + url + "' must be http://HOST:PORT without a path");
  }
  const size_t colon = rest.rfind(':');
  *host = colon == std::string::npos ? rest : rest.substr(0, colon);
  *port = 80;
  if (colon != std::string::npos) {
    const std::string p = rest.substr(colon + 1);
    const auto res = std::from_chars(p.data(), p.data() + p.size(), *port);
    if (res.ec != std::errc() || res.ptr != p.data() + p.size() || *port <= 0 || *port > 65535) {
      return InvalidArgumentError("map URL '" + url + "': bad port '" + p + "'");
    }
  }
  if (host->empty()) return InvalidArgumentError("map URL '" + url + "' has no host");
  return Status::Ok();
}

HttpTransport::HttpTransport(std::string base_url, std::unique_ptr<Impl> impl)
    : base_url_(std::move(base_url)), impl_(std::move(impl)) {}
HttpTransport::~HttpTransport() = default;

StatusOr<std::unique_ptr<HttpTransport>> HttpTransport::Create(
    const std::string& base_url, const HttpTransportOptions& options) {
  RL_RETURN_IF_ERROR(options.Validate());
  std::string host;
  int port = 0;
  RL_RETURN_IF_ERROR(ParseHttpUrl(base_url, &host, &port));
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  impl->client = std::make_unique<httplib::Client>(host, port);
  const auto to_usec = [](double s) { return static_cast<time_t>(std::llround(s * 1e6)); };
  impl->client->set_connection_timeout(0, to_usec(options.connect_timeout_s));
  impl->client->set_read_timeout(0, to_usec(options.read_timeout_s));
  impl->client->set_write_timeout(0, to_usec(options.read_timeout_s));
  impl->client->set_keep_alive(true);
  return std::unique_ptr<HttpTransport>(new HttpTransport(base_url, std::move(impl)));
}

namespace {

httplib::Headers ToHeaders(const std::map<std::string, std::string>& headers,
                           const std::string& token) {
  httplib::Headers out;
  for (const auto& [k, v] : headers) out.emplace(k, v);
  if (!token.empty()) out.emplace("Authorization", "Bearer " + token);
  return out;
}

StatusOr<HttpResponse> Convert(const httplib::Result& result, const std::string& what) {
  if (!result) {
    return UnavailableError(what + ": " + httplib::to_string(result.error()));
  }
  HttpResponse response;
  response.status = result->status;
  response.body = result->body;
  for (const auto& [k, v] : result->headers) {
    std::string lower = k;
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    response.headers[lower] = v;
  }
  return response;
}

}  // namespace

StatusOr<HttpResponse> HttpTransport::Get(const std::string& path_and_query,
                                          const std::map<std::string, std::string>& headers) {
  const auto result =
      impl_->client->Get(path_and_query, ToHeaders(headers, impl_->options.bearer_token));
  return Convert(result, "GET " + base_url_ + path_and_query);
}

StatusOr<HttpResponse> HttpTransport::Post(const std::string& path, const std::string& body,
                                           const std::string& content_type,
                                           const std::map<std::string, std::string>& headers) {
  const auto result = impl_->client->Post(path, ToHeaders(headers, impl_->options.bearer_token),
                                          body, content_type);
  return Convert(result, "POST " + base_url_ + path);
}

}  // namespace rl::client
