// `localizer run --map http://...` end to end: real drivesim, mapctl, mapserver and localizer
// processes on loopback, a real SQLite map, the real observation store behind the server.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <netinet/in.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "common/json.h"
#include "localizer/eval/localization_eval.h"
#include "localizer/io/drive_log.h"
#include "mapdb/observation_store.h"
#include "tests/helpers/server_harness.h"
#include "tests/helpers/test_paths.h"

extern char** environ;

namespace rl {
namespace {

namespace fs = std::filesystem;

constexpr char kToken[] = "vehicle-token-for-run-http-test";
const std::string kBin = std::string(RL_BINARY_DIR) + "/bin/";

std::string ReadText(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// Starts `args` with stdout and stderr into `log_path`; returns the pid.
pid_t Spawn(const std::vector<std::string>& args, const std::string& log_path) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

int WaitExit(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1000;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

int RunToEnd(const std::vector<std::string>& args, const std::string& log_path) {
  const pid_t pid = Spawn(args, log_path);
  return pid < 0 ? -1000 : WaitExit(pid);
}

// A loopback port nobody listens on (bound and released).
int ClosedPort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
  socklen_t len = sizeof(addr);
  getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  close(fd);
  return ntohs(addr.sin_port);
}

json::Value ReadJson(const std::string& path) {
  auto v = json::Parse(ReadText(path));
  EXPECT_TRUE(v.ok()) << path << ": " << v.status().ToString();
  return v.ok() ? *v : json::Value();
}

double Number(const json::Value& v, const std::string& object, const std::string& key) {
  const json::Value* o = v.Find(object);
  if (o == nullptr) return -1.0;
  const json::Value* n = o->Find(key);
  return n != nullptr && n->is_number() ? n->as_number() : -1.0;
}

int64_t QueuedFiles(const std::string& dir) {
  int64_t n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) n += e.path().extension() == ".batch" ? 1 : 0;
  return n;
}

// One short simulated city drive (lidar, camera, wheel, IMU, GNSS; the radar model is left out
// to keep the test short), its prior map imported into SQLite, and a token file.
class RunHttpMapTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(testing::MakeTempDir("run_http_map"));
    const std::string drive = *dir_ + "/drive";
    ASSERT_EQ(RunToEnd({kBin + "drivesim", "--scenario", "city", "--vehicle", "car", "--seed", "11", "--duration",
                   "40", "--out", drive, "--quiet"},
                  *dir_ + "/drivesim.log"),
              0)
        << ReadText(*dir_ + "/drivesim.log");
    ASSERT_EQ(RunToEnd({kBin + "mapctl", "import", "--db", *dir_ + "/map.sqlite", drive + "/map.geojson"},
                  *dir_ + "/mapctl.log"),
              0)
        << ReadText(*dir_ + "/mapctl.log");
    std::ofstream(*dir_ + "/tokens.txt") << kToken << " vehicle car-1\n";
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }

  static std::string Drive() { return *dir_ + "/drive"; }

  StatusOr<std::unique_ptr<testing::MapserverProcess>> StartServer() const {
    return testing::MapserverProcess::Start({"--db", *dir_ + "/map.sqlite", "--tokens", *dir_ + "/tokens.txt",
                                             "--merge-interval-s", "0"});
  }

  static std::vector<std::string> RunArgs(const std::string& out, const std::string& map) {
    return {kBin + "localizer", "run", "--drive", Drive(), "--out", out, "--map", map,
            "--sensors", "lidar,camera,wheel,imu,gnss"};
  }

  static std::vector<std::string> HttpArgs(const std::string& out, int port) {
    auto a = RunArgs(out, "http://127.0.0.1:" + std::to_string(port));
    for (const char* s : {"--token", kToken, "--vehicle-id", "car-1"}) a.push_back(s);
    return a;
  }

  static eval::LocalizationEval Accuracy(const std::string& out) {
    auto log = io::DriveLog::Open(Drive());
    EXPECT_TRUE(log.ok());
    auto truth = log->ReadAllTruth();
    auto poses = io::ReadAllPoses(out + "/poses.csv");
    EXPECT_TRUE(truth.ok() && poses.ok());
    return eval::EvaluateLocalization(*truth, *poses);
  }

  static std::string* dir_;
};
std::string* RunHttpMapTest::dir_ = nullptr;

TEST_F(RunHttpMapTest, LocalizesAgainstTheServerAsWellAsAgainstTheFileAndPushesBatches) {
  const std::string file_out = *dir_ + "/run_file";
  ASSERT_EQ(RunToEnd(RunArgs(file_out, *dir_ + "/map.sqlite"), *dir_ + "/run_file.log"), 0)
      << ReadText(*dir_ + "/run_file.log");

  auto server = StartServer();
  ASSERT_TRUE(server.ok()) << server.status().ToString();
  const std::string http_out = *dir_ + "/run_http";
  ASSERT_EQ(RunToEnd(HttpArgs(http_out, (*server)->port()), *dir_ + "/run_http.log"), 0)
      << ReadText(*dir_ + "/run_http.log");
  const std::string log = ReadText(*dir_ + "/run_http.log");
  EXPECT_NE(log.find("run: map http://127.0.0.1:"), std::string::npos) << log;
  EXPECT_NE(log.find("run: observations: "), std::string::npos) << log;

  const eval::LocalizationEval file = Accuracy(file_out);
  const eval::LocalizationEval http = Accuracy(http_out);
  ASSERT_GT(file.absolute.count, 600);
  ASSERT_GT(http.absolute.count, 600);
  std::printf("file map: abs 1 sigma %.3f m, 2 sigma %.3f m; http map: %.3f m, %.3f m\n", file.absolute.sigma1,
              file.absolute.sigma2, http.absolute.sigma1, http.absolute.sigma2);
  // Same landmarks, same localizer: the tiles around the vehicle give the same accuracy up to
  // the few cycles in which the set grows (measured: README, localizer/client).
  EXPECT_LE(http.absolute.sigma1, file.absolute.sigma1 + 0.05);
  EXPECT_LE(http.absolute.sigma2, file.absolute.sigma2 + 0.10);

  const json::Value summary = ReadJson(http_out + "/run_summary.json");
  const double batches = Number(summary, "observation_upload", "batches");
  EXPECT_GE(batches, 3.0);  // 40 s of drive, one batch per 10 s.
  EXPECT_EQ(Number(summary, "observation_upload", "sent"), batches);
  EXPECT_EQ(Number(summary, "observation_upload", "queued"), 0.0);
  EXPECT_EQ(Number(summary, "observation_upload", "rejected"), 0.0);
  EXPECT_GT(Number(summary, "observation_upload", "associated"), 20.0);
  EXPECT_GT(Number(summary, "map_service", "tile_downloads"), 0.0);
  EXPECT_EQ(QueuedFiles(http_out + "/upload_queue"), 0);

  // What the server stored.
  server->reset();
  auto store = mapdb::ObservationStore::Open(*dir_ + "/map.sqlite", false);
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  auto stats = (*store)->Stats();
  ASSERT_TRUE(stats.ok()) << stats.status().ToString();
  EXPECT_EQ(stats->batches, static_cast<int64_t>(batches));
  EXPECT_EQ(stats->observations, static_cast<int64_t>(Number(summary, "observation_upload", "associated")));
  EXPECT_EQ(stats->candidates, static_cast<int64_t>(Number(summary, "observation_upload", "candidates")));
  EXPECT_EQ(stats->negative, static_cast<int64_t>(Number(summary, "observation_upload", "negative")));
  EXPECT_EQ(stats->vehicles, 1);

  // The server down: the same drive from the disk cache of the run above, batches queued.
  const int dead = ClosedPort();
  const std::string cached_out = *dir_ + "/run_cached";
  auto args = HttpArgs(cached_out, dead);
  for (const std::string& s : {std::string("--map-cache"), http_out + "/map_cache", std::string("--map-wait"),
                               std::string("2"), std::string("--flush-timeout"), std::string("1")}) {
    args.push_back(s);
  }
  ASSERT_EQ(RunToEnd(args, *dir_ + "/run_cached.log"), 0) << ReadText(*dir_ + "/run_cached.log");
  const std::string cached_log = ReadText(*dir_ + "/run_cached.log");
  EXPECT_NE(cached_log.find("unreachable"), std::string::npos) << cached_log;
  EXPECT_NE(cached_log.find("cached tiles"), std::string::npos) << cached_log;
  const eval::LocalizationEval cached = Accuracy(cached_out);
  EXPECT_LE(cached.absolute.sigma1, file.absolute.sigma1 + 0.05);
  const json::Value cs = ReadJson(cached_out + "/run_summary.json");
  EXPECT_GE(Number(cs, "observation_upload", "queued"), 3.0);
  EXPECT_EQ(Number(cs, "observation_upload", "sent"), 0.0);
  EXPECT_EQ(QueuedFiles(cached_out + "/upload_queue"), Number(cs, "observation_upload", "queued"));
}

TEST_F(RunHttpMapTest, ServerDownFromTheStartWithoutCacheRunsInMappingMode) {
  const std::string out = *dir_ + "/run_down";
  auto args = HttpArgs(out, ClosedPort());
  for (const char* s : {"--map-wait", "2", "--flush-timeout", "1"}) args.push_back(s);
  ASSERT_EQ(RunToEnd(args, *dir_ + "/run_down.log"), 0) << ReadText(*dir_ + "/run_down.log");
  const std::string log = ReadText(*dir_ + "/run_down.log");
  EXPECT_NE(log.find("unreachable"), std::string::npos) << log;
  EXPECT_NE(log.find("mapping mode"), std::string::npos) << log;
  EXPECT_NE(log.find("queued"), std::string::npos) << log;
  const json::Value summary = ReadJson(out + "/run_summary.json");
  EXPECT_EQ(Number(summary, "map_service", "landmarks"), 0.0);
  EXPECT_FALSE(summary.Find("map_service")->Find("server_reachable_at_start")->as_bool());
  // Mapping mode with GNSS still gives poses, and candidates (no map: nothing associated).
  EXPECT_GT(Accuracy(out).absolute.count, 600);
  EXPECT_GE(Number(summary, "observation_upload", "batches"), 1.0);
  EXPECT_EQ(Number(summary, "observation_upload", "associated"), 0.0);
  EXPECT_EQ(QueuedFiles(out + "/upload_queue"), Number(summary, "observation_upload", "batches"));
  // Bounded: the end of the run waited no longer than --flush-timeout for the dead server.
  EXPECT_LT(Number(summary, "observation_upload", "flush_wall_s"), 1.5);
}

TEST_F(RunHttpMapTest, ServerKilledMidRunLeavesUnsentBatchesQueuedOnDisk) {
  auto server = StartServer();
  ASSERT_TRUE(server.ok()) << server.status().ToString();
  const std::string out = *dir_ + "/run_killed";
  auto args = HttpArgs(out, (*server)->port());
  for (const char* s : {"--flush-timeout", "1", "--drive-id", "killed-drive"}) args.push_back(s);
  const std::string log_path = *dir_ + "/run_killed.log";
  const pid_t pid = Spawn(args, log_path);
  ASSERT_GT(pid, 0);
  // Kill the server once the localizer is half way through the drive.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  while (ReadText(log_path).find("run: 50 %") == std::string::npos && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_NE(ReadText(log_path).find("run: 50 %"), std::string::npos) << ReadText(log_path);
  (*server)->Signal(SIGKILL);
  ASSERT_EQ(WaitExit(pid), 0) << ReadText(log_path);
  const json::Value summary = ReadJson(out + "/run_summary.json");
  const double queued = Number(summary, "observation_upload", "queued");
  EXPECT_GE(queued, 1.0);  // At least the batches after the kill.
  EXPECT_EQ(Number(summary, "observation_upload", "sent") + queued, Number(summary, "observation_upload", "batches"));
  EXPECT_EQ(QueuedFiles(out + "/upload_queue"), queued);
  EXPECT_NE(ReadText(log_path).find("not drained"), std::string::npos) << ReadText(log_path);
}

}  // namespace
}  // namespace rl
