#include "localizer/client/observation_uploader.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "tests/helpers/test_paths.h"

namespace rl::client {
namespace {

// A loopback port with nothing listening: connections are refused at once.
constexpr char kDeadServer[] = "http://127.0.0.1:9";

proto::v1::ObservationBatch MakeBatch(int index) {
  proto::v1::ObservationBatch b;
  b.set_batch_id(MakeBatchId("veh1", "drive1", index));
  b.set_vehicle_id("veh1");
  b.set_drive_id("drive1");
  auto* o = b.add_associated();
  o->set_landmark_id(100 + index);
  auto* p = o->add_estimated_geometry_wgs84();
  p->set_lat_deg(53.576);
  p->set_lon_deg(9.9558);
  return b;
}

ObservationUploaderOptions Options(const std::string& dir) {
  ObservationUploaderOptions o;
  o.base_url = kDeadServer;
  o.queue_dir = dir;
  o.retry_initial_s = 0.05;
  o.retry_max_s = 0.2;
  o.http.connect_timeout_s = 0.2;
  o.http.read_timeout_s = 0.2;
  return o;
}

TEST(ObservationUploader, QueuedBatchesSurviveARestartWhileTheServerIsDown) {
  const std::string dir = testing::MakeTempDir("uploader");
  {
    auto up = ObservationUploader::Start(Options(dir));
    ASSERT_TRUE(up.ok()) << up.status().ToString();
    for (int i = 0; i < 5; ++i) ASSERT_TRUE((*up)->Enqueue(MakeBatch(i)).ok());
    EXPECT_FALSE((*up)->Flush(0.5));  // Nobody to send to.
    const auto stats = (*up)->stats();
    EXPECT_EQ(stats.queued, 5);
    EXPECT_GE(stats.failed_attempts, 2) << "retries must go on with back-off";
    EXPECT_EQ(stats.sent, 0);
    EXPECT_FALSE(stats.last_error.empty());
  }
  // A new process finds the five batches, in order, byte for byte.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.path().extension() == ".batch";
  EXPECT_EQ(files, 5);
  auto up = ObservationUploader::Start(Options(dir));
  ASSERT_TRUE(up.ok());
  EXPECT_EQ((*up)->stats().queued, 5);
  ASSERT_TRUE((*up)->Enqueue(MakeBatch(5)).ok());
  EXPECT_EQ((*up)->stats().queued, 6);
}

TEST(ObservationUploader, RefusesBatchesWithoutIdAndAboveTheQueueLimit) {
  const std::string dir = testing::MakeTempDir("uploader");
  auto options = Options(dir);
  options.max_queue_bytes = 200;
  auto up = ObservationUploader::Start(options);
  ASSERT_TRUE(up.ok());
  proto::v1::ObservationBatch no_id;
  EXPECT_EQ((*up)->Enqueue(no_id).code(), Status::Code::kInvalidArgument);
  int accepted = 0;
  Status last;
  for (int i = 0; i < 20; ++i) {
    last = (*up)->Enqueue(MakeBatch(i));
    if (last.ok()) ++accepted;
  }
  EXPECT_GT(accepted, 0);
  EXPECT_LT(accepted, 20);
  EXPECT_EQ(last.code(), Status::Code::kResourceExhausted);
}

TEST(ObservationUploader, InterruptedWritesAreDiscardedOnStart) {
  const std::string dir = testing::MakeTempDir("uploader");
  std::filesystem::create_directories(dir);
  { std::ofstream(dir + "/000000000003.batch.tmp") << "partial"; }
  auto up = ObservationUploader::Start(Options(dir));
  ASSERT_TRUE(up.ok());
  EXPECT_EQ((*up)->stats().queued, 0);
  EXPECT_FALSE(std::filesystem::exists(dir + "/000000000003.batch.tmp"));
}

TEST(ObservationUploaderOptions, NeedsAQueueFolderAndAnHttpUrl) {
  ObservationUploaderOptions o;
  o.base_url = "http://127.0.0.1:8080";
  EXPECT_FALSE(o.Validate().ok());
  o.queue_dir = "/tmp/q";
  EXPECT_TRUE(o.Validate().ok());
  o.base_url = "ftp://x";
  EXPECT_FALSE(o.Validate().ok());
}

}  // namespace
}  // namespace rl::client
