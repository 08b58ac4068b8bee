#include "localizer/client/observation_uploader.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <unistd.h>

#include "proto/map.pb.h"

namespace rl::client {
namespace {

namespace fs = std::filesystem;

constexpr char kBatchExtension[] = ".batch";

// "000000000042" so that the directory order is the upload order.
std::string SequenceName(int64_t sequence) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%012lld", static_cast<long long>(sequence));
  return buf;
}

Status WriteDurably(const std::string& path, const std::string& data) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) return UnavailableError("cannot write '" + tmp + "': " + std::strerror(errno));
  const bool written = std::fwrite(data.data(), 1, data.size(), f) == data.size();
  const bool synced = std::fflush(f) == 0 && ::fsync(fileno(f)) == 0;
  std::fclose(f);
  if (!written || !synced) {
    std::remove(tmp.c_str());
    return UnavailableError("cannot write '" + tmp + "' (disk full?)");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    return UnavailableError("cannot rename '" + tmp + "': " + std::strerror(errno));
  }
  return Status::Ok();
}

bool ReadFile(const std::string& path, std::string* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::stringstream buf;
  buf << in.rdbuf();
  *out = buf.str();
  return true;
}

// Server faults, timeouts and rate limits pass; so does a token problem (401/403): that is
// the vehicle's configuration, not the batch's fault, so the batch stays queued until fixed.
bool IsRetryable(int http_status) {
  return http_status >= 500 || http_status == 408 || http_status == 429 || http_status == 401 ||
         http_status == 403;
}

}  // namespace

std::string MakeBatchId(const std::string& vehicle_id, const std::string& drive_id, int64_t index) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06lld", static_cast<long long>(index));
  return vehicle_id + "/" + drive_id + "/" + buf;
}

Status ObservationUploaderOptions::Validate() const {
  std::string host;
  int port = 0;
  RL_RETURN_IF_ERROR(ParseHttpUrl(base_url, &host, &port));
  RL_RETURN_IF_ERROR(http.Validate());
  if (queue_dir.empty()) return InvalidArgumentError("observation uploader needs a queue_dir");
  if (!(retry_initial_s > 0.0) || !(retry_max_s >= retry_initial_s) || !std::isfinite(retry_max_s)) {
    return InvalidArgumentError("observation uploader retry intervals must be positive");
  }
  if (max_queue_bytes <= 0) return InvalidArgumentError("max_queue_bytes must be positive");
  return Status::Ok();
}

StatusOr<std::unique_ptr<ObservationUploader>> ObservationUploader::Start(
    const ObservationUploaderOptions& options) {
  RL_RETURN_IF_ERROR(options.Validate());
  std::error_code ec;
  fs::create_directories(fs::path(options.queue_dir) / "rejected", ec);
  if (ec) return UnavailableError("queue folder '" + options.queue_dir + "': " + ec.message());
  ObservationUploaderOptions with_token = options;
  if (with_token.http.bearer_token.empty()) with_token.http.bearer_token = options.vehicle_token;
  std::unique_ptr<ObservationUploader> up(new ObservationUploader(with_token));
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(options.queue_dir, ec)) {
    const auto path = entry.path();
    if (path.extension() == ".tmp") {
      fs::remove(path, ec);  // A write that never completed was never acknowledged to anyone.
    } else if (path.extension() == kBatchExtension) {
      files.push_back(path.string());
    }
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    const int64_t bytes = static_cast<int64_t>(fs::file_size(f, ec));
    up->queue_.push_back({f, bytes});
    up->queue_bytes_ += bytes;
    const std::string stem = fs::path(f).stem().string();
    up->next_sequence_ = std::max<int64_t>(up->next_sequence_, std::atoll(stem.c_str()) + 1);
  }
  up->stats_.queued = static_cast<int64_t>(up->queue_.size());
  up->worker_ = std::thread([u = up.get()] { u->WorkerLoop(); });
  return up;
}

ObservationUploader::~ObservationUploader() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (worker_.joinable()) worker_.join();
}

Status ObservationUploader::Enqueue(const proto::v1::ObservationBatch& batch) {
  if (batch.batch_id().empty()) return InvalidArgumentError("observation batch without batch_id");
  std::string data;
  if (!batch.SerializeToString(&data)) return InternalError("cannot serialize observation batch");
  std::unique_lock<std::mutex> lock(mutex_);
  if (queue_bytes_ + static_cast<int64_t>(data.size()) > options_.max_queue_bytes) {
    return ResourceExhaustedError("observation queue full (" + std::to_string(queue_bytes_) +
                                  " bytes waiting); batch " + batch.batch_id() + " not queued");
  }
  const std::string path =
      (fs::path(options_.queue_dir) / (SequenceName(next_sequence_++) + kBatchExtension)).string();
  RL_RETURN_IF_ERROR(WriteDurably(path, data));
  queue_.push_back({path, static_cast<int64_t>(data.size())});
  queue_bytes_ += static_cast<int64_t>(data.size());
  stats_.queued = static_cast<int64_t>(queue_.size());
  lock.unlock();
  wake_.notify_all();
  return Status::Ok();
}

bool ObservationUploader::Flush(double timeout_s) {
  std::unique_lock<std::mutex> lock(mutex_);
  return wake_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                        [&] { return queue_.empty() && !sending_; });
}

ObservationUploaderStats ObservationUploader::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

bool ObservationUploader::SendOne(HttpTransport& http, const Queued& item) {
  std::string body;
  if (!ReadFile(item.path, &body)) {
    std::lock_guard<std::mutex> lock(mutex_);
    stats_.last_error = "cannot read queued batch " + item.path;
    ++stats_.failed_attempts;
    return false;
  }
  const auto response =
      http.Post("/api/v1/observations", body, "application/x-protobuf",
                {{"Accept", "application/x-protobuf"}});
  std::lock_guard<std::mutex> lock(mutex_);
  if (!response.ok()) {
    ++stats_.failed_attempts;
    stats_.last_error = response.status().message();
    return false;
  }
  const int code = response->status;
  if (code >= 200 && code < 300) {
    proto::v1::ObservationBatchAck ack;
    if (ack.ParseFromString(response->body) && ack.duplicate()) {
      ++stats_.duplicates;
    } else {
      ++stats_.sent;
    }
    std::error_code ec;
    fs::remove(item.path, ec);
    return true;
  }
  if (IsRetryable(code)) {
    ++stats_.failed_attempts;
    stats_.last_error = "POST /api/v1/observations: HTTP " + std::to_string(code);
    return false;
  }
  // The server will never take this batch (malformed, unauthorised, too large): keep it for a
  // person, with the server's reason, and go on with the next one.
  proto::v1::Error error;
  std::string reason = "HTTP " + std::to_string(code);
  if (error.ParseFromString(response->body) && !error.message().empty()) {
    reason += ": " + error.message();
  }
  ++stats_.rejected;
  stats_.last_error = "batch " + item.path + " rejected: " + reason;
  const fs::path target = fs::path(options_.queue_dir) / "rejected" / fs::path(item.path).filename();
  std::error_code ec;
  fs::rename(item.path, target, ec);
  std::ofstream(target.string() + ".reason") << reason << "\n";
  return true;
}

void ObservationUploader::WorkerLoop() {
  double backoff_s = 0.0;
  std::unique_ptr<HttpTransport> http;
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    if (backoff_s > 0.0) {
      wake_.wait_for(lock, std::chrono::duration<double>(backoff_s), [&] { return stop_; });
    } else {
      wake_.wait(lock, [&] { return stop_ || !queue_.empty(); });
    }
    if (stop_) break;
    if (queue_.empty()) {
      backoff_s = 0.0;
      continue;
    }
    const Queued item = queue_.front();
    sending_ = true;
    lock.unlock();
    if (!http) {
      auto created = HttpTransport::Create(options_.base_url, options_.http);
      if (created.ok()) http = std::move(*created);
    }
    const bool done = http != nullptr && SendOne(*http, item);
    lock.lock();
    sending_ = false;
    if (done) {
      queue_.pop_front();
      queue_bytes_ -= item.bytes;
      stats_.queued = static_cast<int64_t>(queue_.size());
      backoff_s = 0.0;
    } else {
      http.reset();  // A fresh connection for the retry.
      backoff_s = backoff_s == 0.0 ? options_.retry_initial_s
                                   : std::min(options_.retry_max_s, 2.0 * backoff_s);
    }
    wake_.notify_all();
  }
}

}  // namespace rl::client
