#include "server/metrics.h"

#include <gtest/gtest.h>

#include <sstream>

namespace rl::server {
namespace {

// The value of the sample line that starts with `series` (name and labels), or -1.
double Sample(const std::string& text, const std::string& series) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(series + " ", 0) == 0) return std::stod(line.substr(series.size() + 1));
  }
  return -1.0;
}

TEST(Metrics, CountsAndCumulativeHistogramByRouteAndStatus) {
  Metrics metrics;
  metrics.Record("/api/v1/tiles/{id}", 200, 0.0002, 100);
  metrics.Record("/api/v1/tiles/{id}", 200, 0.003, 50);
  metrics.Record("/api/v1/tiles/{id}", 200, 7.0, 10);
  metrics.Record("/api/v1/tiles/{id}", 404, 0.0001, 20);
  const std::string text = metrics.RenderPrometheus();
  const std::string ok = "route=\"/api/v1/tiles/{id}\",status=\"200\"";
  EXPECT_EQ(Sample(text, "mapserver_http_requests_total{" + ok + "}"), 3);
  EXPECT_EQ(Sample(text, "mapserver_http_requests_total{route=\"/api/v1/tiles/{id}\",status=\"404\"}"),
            1);
  EXPECT_EQ(Sample(text, "mapserver_http_request_duration_seconds_bucket{" + ok + ",le=\"0.0001\"}"), 0);
  EXPECT_EQ(Sample(text, "mapserver_http_request_duration_seconds_bucket{" + ok + ",le=\"0.00025\"}"), 1);
  EXPECT_EQ(Sample(text, "mapserver_http_request_duration_seconds_bucket{" + ok + ",le=\"0.005\"}"), 2);
  EXPECT_EQ(Sample(text, "mapserver_http_request_duration_seconds_bucket{" + ok + ",le=\"2.5\"}"), 2);
  EXPECT_EQ(Sample(text, "mapserver_http_request_duration_seconds_bucket{" + ok + ",le=\"+Inf\"}"), 3);
  EXPECT_NEAR(Sample(text, "mapserver_http_request_duration_seconds_sum{" + ok + "}"), 7.0032, 1e-9);
  EXPECT_EQ(Sample(text, "mapserver_http_request_duration_seconds_count{" + ok + "}"), 3);
  EXPECT_EQ(Sample(text, "mapserver_http_response_bytes_total{" + ok + "}"), 160);
  EXPECT_NE(text.find("# TYPE mapserver_http_request_duration_seconds histogram"),
            std::string::npos);
  EXPECT_EQ(metrics.Count("/api/v1/tiles/{id}", 200), 3u);
  EXPECT_EQ(metrics.Count("/nope", 200), 0u);
}

TEST(Metrics, LabelValuesAreEscaped) {
  EXPECT_EQ(EscapeLabelValue("a\"b\\c\nd"), "a\\\"b\\\\c\\nd");
}

TEST(Metrics, EveryLineIsACommentOrANameValuePair) {
  Metrics metrics;
  metrics.Record("/healthz", 200, 0.001, 3);
  std::string text = metrics.RenderPrometheus();
  AppendGauge("mapserver_db_size_bytes", "Size.", 4096, &text);
  std::istringstream in(text);
  std::string line;
  int samples = 0;
  while (std::getline(in, line)) {
    if (line.rfind("# HELP ", 0) == 0 || line.rfind("# TYPE ", 0) == 0) continue;
    const size_t space = line.rfind(' ');
    ASSERT_NE(space, std::string::npos) << line;
    const std::string value = line.substr(space + 1);
    EXPECT_TRUE(value == "+Inf" || std::isdigit(static_cast<unsigned char>(value[0])))
        << line;
    ++samples;
  }
  EXPECT_GT(samples, 15);
  EXPECT_EQ(text.back(), '\n');
}

}  // namespace
}  // namespace rl::server
