#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "common/status.h"
#include "localizer/client/http_transport.h"
#include "proto/observation.pb.h"

namespace rl::client {

struct ObservationUploaderOptions {
  std::string base_url;                 // "http://127.0.0.1:8080".
  std::string queue_dir;                // Required: unsent batches live here across restarts.
  std::string vehicle_token;            // Sent as a bearer token.
  HttpTransportOptions http;
  // Failed uploads are retried after a wait that doubles from the first value to the second.
  double retry_initial_s = 1.0;
  double retry_max_s = 60.0;
  // Enqueue() refuses new batches (ResourceExhausted) above this much queued data, rather
  // than filling the disk; nothing queued is ever dropped.
  int64_t max_queue_bytes = 256ll << 20;
  Status Validate() const;
};

struct ObservationUploaderStats {
  int64_t queued = 0;                   // Batches waiting now.
  int64_t sent = 0;                     // Acknowledged by the server (2xx).
  int64_t duplicates = 0;               // Acknowledged as already stored.
  int64_t rejected = 0;                 // 4xx: moved to queue_dir/rejected/ with the reason.
  int64_t failed_attempts = 0;          // Network errors and 5xx/408/429, retried.
  std::string last_error;
};

// Pushes observation batches (POST /api/v1/observations, Protobuf) from an on-disk queue.
// Enqueue() returns once the batch is durably on disk (written, fsynced, renamed), so a crash
// or restart never loses it; a worker thread uploads the queue in order, retrying with
// exponential back-off. Every batch has a unique batch_id, and the server stores a batch id
// once, so a retry after a lost acknowledgement never counts twice.
class ObservationUploader {
 public:
  static StatusOr<std::unique_ptr<ObservationUploader>> Start(
      const ObservationUploaderOptions& options);
  ~ObservationUploader();
  ObservationUploader(const ObservationUploader&) = delete;
  ObservationUploader& operator=(const ObservationUploader&) = delete;

  Status Enqueue(const proto::v1::ObservationBatch& batch);
  // Waits until the queue is empty or the timeout passed; true when empty.
  bool Flush(double timeout_s);
  ObservationUploaderStats stats() const;

 private:
  explicit ObservationUploader(ObservationUploaderOptions options) : options_(std::move(options)) {}
  struct Queued {
    std::string path;
    int64_t bytes = 0;
  };
  void WorkerLoop();
  // Sends one queued file; returns true when it left the queue (sent, duplicate or rejected).
  bool SendOne(HttpTransport& http, const Queued& item);

  const ObservationUploaderOptions options_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Queued> queue_;
  int64_t queue_bytes_ = 0;
  int64_t next_sequence_ = 0;
  bool stop_ = false;
  bool sending_ = false;
  ObservationUploaderStats stats_;
  std::thread worker_;
};

// A batch id that is unique per vehicle, drive and batch index ("veh1/drive7/000042").
std::string MakeBatchId(const std::string& vehicle_id, const std::string& drive_id, int64_t index);

}  // namespace rl::client
