#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace rl::server {

// Request counters and latency histograms by route pattern and status code, rendered in the
// Prometheus text exposition format (version 0.0.4). Routes are the router's patterns
// ("/api/v1/tiles/{id}"), never raw paths, so the label set stays bounded.
// Thread-safe: Record() takes a mutex for a few map updates (well under a microsecond).
class Metrics {
 public:
  // Upper bounds of the latency buckets in seconds (Prometheus `le`), +Inf implied.
  static constexpr std::array<double, 14> kLatencyBucketsS = {
      0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005, 0.01,
      0.025,  0.05,    0.1,    0.25,  0.5,    1.0,   2.5};

  void Record(const std::string& route, int status, double latency_s, uint64_t response_bytes);

  // The request families: mapserver_http_requests_total, mapserver_http_request_duration_seconds
  // (histogram) and mapserver_http_response_bytes_total.
  std::string RenderPrometheus() const;

  // Requests recorded for (route, status); 0 when none. For tests and logs.
  uint64_t Count(const std::string& route, int status) const;

 private:
  struct Series {
    uint64_t count = 0;
    double sum_s = 0.0;
    uint64_t bytes = 0;
    std::array<uint64_t, kLatencyBucketsS.size()> buckets{};  // Non-cumulative.
  };
  mutable std::mutex mutex_;
  std::map<std::pair<std::string, int>, Series> series_;
};

// Escapes a Prometheus label value (backslash, double quote, newline).
std::string EscapeLabelValue(const std::string& value);

// Appends one gauge family with a single sample: "# HELP", "# TYPE name gauge", "name value".
void AppendGauge(const std::string& name, const std::string& help, double value,
                 std::string* out);

}  // namespace rl::server
