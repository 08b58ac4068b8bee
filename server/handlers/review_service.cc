#include "server/handlers/review_service.h"

#include <chrono>

#include "server/handlers/review.h"
#include "server/handlers/static_files.h"

namespace rl::server {

FleetApi::FleetApi(mapdb::MapStore& map, mapdb::ObservationStore& fleet, TokenStore tokens,
                   FleetApiOptions options)
    : map_(map),
      fleet_(fleet),
      tokens_(std::move(tokens)),
      options_(std::move(options)),
      limiter_(options_.uploads_per_s, options_.upload_burst),
      review_(map, fleet) {}

void FleetApi::Register(MapService* service) {
  service->AddRoute("POST", "/api/v1/observations", [this](const Request& r) {
    return HandlePostObservations(r, fleet_, tokens_, &limiter_, options_.ingest);
  });
  service->AddRoute("GET", "/api/v1/changes",
                    [this](const Request& r) { return HandleListChanges(r, review_, tokens_); });
  service->AddRoute("GET", "/api/v1/changes/{id}",
                    [this](const Request& r) { return HandleGetChange(r, review_, tokens_); });
  service->AddRoute("POST", "/api/v1/changes/{id}/approve", [this](const Request& r) {
    return HandleDecideChange(r, review_, tokens_, true);
  });
  service->AddRoute("POST", "/api/v1/changes/{id}/reject", [this](const Request& r) {
    return HandleDecideChange(r, review_, tokens_, false);
  });
  service->AddRoute("POST", "/api/v1/revert",
                    [this](const Request& r) { return HandleRevert(r, review_, tokens_); });
  service->AddRoute("GET", "/api/v1/audit",
                    [this](const Request& r) { return HandleAudit(r, review_, tokens_); });
  service->AddRoute("GET", "/api/v1/revisions",
                    [this](const Request& r) { return HandleRevisions(r, map_); });
  service->AddRoute("GET", "/api/v1/fleet/stats",
                    [this](const Request& r) { return HandleFleetStats(r, fleet_); });
  if (!options_.web_root.empty()) {
    for (const char* pattern : {"/", "/{file}", "/vendor/{file}", "/vendor/images/{file}"}) {
      service->AddRoute("GET", pattern, [this](const Request& r) {
        return HandleStaticFile(r, options_.web_root);
      });
    }
  }
}

MergeScheduler::MergeScheduler(mapdb::MapStore& map, mapdb::ObservationStore& fleet,
                               mapdb::ReviewStore& review, mapdb::MergeOptions options,
                               double interval_s, const Logger* logger)
    : map_(map),
      fleet_(fleet),
      review_(review),
      options_(std::move(options)),
      interval_s_(interval_s),
      logger_(logger) {
  thread_ = std::thread([this] { Loop(); });
}

MergeScheduler::~MergeScheduler() { Stop(); }

void MergeScheduler::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void MergeScheduler::Loop() {
  std::unique_lock<std::mutex> lock(mu_);
  while (!stop_) {
    wake_.wait_for(lock, std::chrono::duration<double>(interval_s_), [&] { return stop_; });
    if (stop_) break;
    lock.unlock();
    const double now = std::chrono::duration<double>(
                           std::chrono::system_clock::now().time_since_epoch()).count();
    const StatusOr<mapdb::MergeReport> report =
        mapdb::RunMerge(map_, fleet_, review_, options_, now);
    if (logger_ != nullptr) {
      if (!report.ok()) {
        logger_->Log(LogLevel::kError, "merge failed: " + report.status().message());
      } else if (report->batches_merged > 0 || report->approved_applied > 0) {
        logger_->Log(LogLevel::kInfo,
                     "merge: batches=" + std::to_string(report->batches_merged) +
                         " landmarks=" + std::to_string(report->landmarks_examined) +
                         " auto_refined=" + std::to_string(report->refinements_applied) +
                         " proposed=" + std::to_string(report->proposals_created) +
                         " updated=" + std::to_string(report->proposals_updated) +
                         " revision=" + std::to_string(report->revision.value()));
      }
    }
    lock.lock();
  }
}

}  // namespace rl::server
