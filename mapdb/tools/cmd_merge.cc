// mapctl merge --db DB [--auto-apply-max-m 0.1] [--min-candidate-drives 3] ...

#include <chrono>
#include <cstdio>

#include "mapdb/map_store.h"
#include "mapdb/merge.h"
#include "mapdb/observation_store.h"
#include "mapdb/review_store.h"
#include "mapdb/tools/mapctl_commands.h"

namespace rl::mapdb::tools {

int RunMergeCommand(int argc, const char* const* argv) {
  std::string db;
  MergeOptions options;
  int64_t min_candidate_drives = options.min_candidate_drives;
  int64_t min_negative_drives = options.min_negative_drives;
  FlagParser flags("mapctl merge",
                   "Merges the fleet observations stored since the last merge into the map "
                   "(mapdb/README.md, \"Fleet merge\"): applies small refinements, leaves "
                   "additions, moves, retirements and larger refinements pending for review. "
                   "Do not run it while a mapserver with --merge-interval-s > 0 serves DB.");
  flags.AddString("db", &db, "map database file", /*required=*/true);
  flags.AddDouble("auto-apply-max-m", &options.auto_apply_max_offset_m,
                  "refinements moving a landmark less than this apply without review, m");
  flags.AddDouble("move-min-m", &options.move_min_offset_m,
                  "smallest offset proposed as a move, m");
  flags.AddInt("min-candidate-drives", &min_candidate_drives,
               "distinct drives that must see a new landmark");
  flags.AddInt("min-negative-drives", &min_negative_drives,
               "distinct drives that must miss a landmark before its retirement is proposed");
  flags.AddDouble("min-unseen-span-s", &options.min_unseen_span_s,
                  "time over which the misses must spread before a retirement, s");
  int code = 0;
  if (!ParseFlags(&flags, argc, argv, &code)) return code;
  options.min_candidate_drives = static_cast<int>(min_candidate_drives);
  options.min_negative_drives = static_cast<int>(min_negative_drives);
  MapStoreOptions store_options;
  store_options.create_if_missing = false;
  StatusOr<std::unique_ptr<MapStore>> store = OpenMapStore(db, store_options);
  if (!store.ok()) {
    std::fprintf(stderr, "error: %s\n", store.status().ToString().c_str());
    return 1;
  }
  StatusOr<std::unique_ptr<ObservationStore>> fleet = ObservationStore::Open(db);
  if (!fleet.ok()) {
    std::fprintf(stderr, "error: %s\n", fleet.status().ToString().c_str());
    return 1;
  }
  ReviewStore review(**store, **fleet);
  const double now =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  const StatusOr<MergeReport> r = RunMerge(**store, **fleet, review, options, now);
  if (!r.ok()) {
    std::fprintf(stderr, "error: %s\n", r.status().ToString().c_str());
    return 1;
  }
  std::printf("batches merged        %lld\n", static_cast<long long>(r->batches_merged));
  std::printf("landmarks examined    %lld\n", static_cast<long long>(r->landmarks_examined));
  std::printf("refinements applied   %lld\n", static_cast<long long>(r->refinements_applied));
  std::printf("proposals created     %lld\n", static_cast<long long>(r->proposals_created));
  std::printf("proposals updated     %lld\n", static_cast<long long>(r->proposals_updated));
  std::printf("proposals withdrawn   %lld\n", static_cast<long long>(r->proposals_withdrawn));
  std::printf("candidates absorbed   %lld\n", static_cast<long long>(r->candidates_absorbed));
  std::printf("approved applied      %lld\n", static_cast<long long>(r->approved_applied));
  std::printf("map revision          %lld\n", static_cast<long long>(r->revision.value()));
  return 0;
}

}  // namespace rl::mapdb::tools
