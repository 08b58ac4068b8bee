#include "server/metrics.h"

#include <cmath>
#include <cstdio>

namespace rl::server {
namespace {

std::string FormatDouble(double v) {
  if (std::isinf(v)) return v > 0 ? "+Inf" : "-Inf";
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.9g", v);
  return buffer;
}

std::string Labels(const std::string& route, int status) {
  return "route=\"" + EscapeLabelValue(route) + "\",status=\"" + std::to_string(status) + "\"";
}

}  // namespace

std::string EscapeLabelValue(const std::string& value) {
  std::string out;
  out.reserve(value.size());
  for (char c : value) {
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '"') {
      out += "\\\"";
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out;
}

void AppendGauge(const std::string& name, const std::string& help, double value,
                 std::string* out) {
  *out += "# HELP " + name + " " + help + "\n";
  *out += "# TYPE " + name + " gauge\n";
  *out += name + " " + FormatDouble(value) + "\n";
}

void Metrics::Record(const std::string& route, int status, double latency_s,
                     uint64_t response_bytes) {
  size_t bucket = 0;
  while (bucket < kLatencyBucketsS.size() && latency_s > kLatencyBucketsS[bucket]) ++bucket;
  std::lock_guard<std::mutex> lock(mutex_);
  Series& s = series_[{route, status}];
  ++s.count;
  s.sum_s += latency_s;
  s.bytes += response_bytes;
  if (bucket < kLatencyBucketsS.size()) ++s.buckets[bucket];
}

uint64_t Metrics::Count(const std::string& route, int status) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = series_.find({route, status});
  return it == series_.end() ? 0 : it->second.count;
}

std::string Metrics::RenderPrometheus() const {
  std::map<std::pair<std::string, int>, Series> copy;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    copy = series_;
  }
  std::string out;
  out += "# HELP mapserver_http_requests_total HTTP requests answered, by route and status.\n";
  out += "# TYPE mapserver_http_requests_total counter\n";
  for (const auto& [key, s] : copy) {
    out += "mapserver_http_requests_total{" + Labels(key.first, key.second) + "} " +
           std::to_string(s.count) + "\n";
  }
  out += "# HELP mapserver_http_request_duration_seconds Time from routing to response, by "
         "route and status.\n";
  out += "# TYPE mapserver_http_request_duration_seconds histogram\n";
  for (const auto& [key, s] : copy) {
    const std::string labels = Labels(key.first, key.second);
    uint64_t cumulative = 0;
    for (size_t i = 0; i < kLatencyBucketsS.size(); ++i) {
      cumulative += s.buckets[i];
      out += "mapserver_http_request_duration_seconds_bucket{" + labels + ",le=\"" +
             FormatDouble(kLatencyBucketsS[i]) + "\"} " + std::to_string(cumulative) + "\n";
    }
    out += "mapserver_http_request_duration_seconds_bucket{" + labels + ",le=\"+Inf\"} " +
           std::to_string(s.count) + "\n";
    out += "mapserver_http_request_duration_seconds_sum{" + labels + "} " + FormatDouble(s.sum_s) +
           "\n";
    out += "mapserver_http_request_duration_seconds_count{" + labels + "} " +
           std::to_string(s.count) + "\n";
  }
  out += "# HELP mapserver_http_response_bytes_total Response body bytes sent, by route and "
         "status.\n";
  out += "# TYPE mapserver_http_response_bytes_total counter\n";
  for (const auto& [key, s] : copy) {
    out += "mapserver_http_response_bytes_total{" + Labels(key.first, key.second) + "} " +
           std::to_string(s.bytes) + "\n";
  }
  return out;
}

}  // namespace rl::server
