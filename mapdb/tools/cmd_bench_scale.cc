// mapctl bench-scale: the Scale benchmark of the map store (mapdb/README.md, "Figures").
// For synthetic maps of growing size at a constant city density, measures the store's import
// rate, bytes per landmark on disk, and tile / bbox query latency on a fresh read-only store.

#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "mapdb/map_store.h"
#include "mapdb/tools/mapctl_commands.h"

namespace rl::mapdb::tools {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// CPU time of this thread: on a shared, loaded machine the wall clock also counts waiting.
double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

// CPU time of the whole process (SQLite's sorter may use helper threads: PRAGMA threads).
double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

struct Area {
  double lat0_deg, lon0_deg, dlat_deg, dlon_deg;  // South-west corner and extent.
  LatLon At(double u, double v) const { return LatLon{lat0_deg + u * dlat_deg, lon0_deg + v * dlon_deg}; }
};

// A square of `n / density` km^2 centred on central Germany.
Area AreaFor(int64_t n, double density_per_km2) {
  const double side_km = std::sqrt(static_cast<double>(n) / density_per_km2);
  const double lat_c = 51.0, lon_c = 10.0;
  const double dlat = side_km / 111.32;
  const double dlon = side_km / (111.32 * std::cos(lat_c * M_PI / 180.0));
  return Area{lat_c - dlat / 2, lon_c - dlon / 2, dlat, dlon};
}

// Draw `j` of landmark `i`, uniform in [0, 1): a hash of (i, j) (splitmix64), so that landmark i
// is the same whatever order the map is generated in.
double Draw(int64_t i, uint64_t j) {
  uint64_t z = static_cast<uint64_t>(i) * 0x9E3779B97F4A7C15ull + (j + 1) * 0xD1B54A32D192ED03ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

LatLon Position(int64_t i, const Area& area) { return area.At(Draw(i, 1), Draw(i, 2)); }

// Landmark i of the synthetic map: 40 % poles, 30 % trees, 15 % corners, 15 % walls of 5-20 m.
// Its source id carries i, which is independent of its position (as OSM ids are, roughly).
Landmark Synthetic(int64_t i, const Area& area) {
  Landmark l;
  l.provenance.source_id = "bench:" + std::to_string(i);
  l.provenance.dataset = "bench-scale";
  l.covariance_en_m2 = IsotropicCovariance(0.5);
  const double k = Draw(i, 0);
  const LatLon p = Position(i, area);
  if (k < 0.85) {
    l.landmark_class = k < 0.40 ? LandmarkClass::kPole : k < 0.70 ? LandmarkClass::kTree : LandmarkClass::kCorner;
    l.geometry_wgs84 = {p};
  } else {
    l.landmark_class = LandmarkClass::kWall;
    const double len_m = 5.0 + 15.0 * Draw(i, 3), heading = 2 * M_PI * Draw(i, 4);
    const double dlat = len_m * std::cos(heading) / 111320.0;
    const double dlon = len_m * std::sin(heading) / (111320.0 * std::cos(p.lat_deg * M_PI / 180.0));
    l.geometry_wgs84 = {p, LatLon{p.lat_deg + dlat, p.lon_deg + dlon}};
  }
  return l;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

int64_t FileSize(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 ? static_cast<int64_t>(st.st_size) : 0;
}

struct Row {
  int64_t n = 0;
  double import_s = 0, rate = 0, cpu_rate = 0, process_cpu_rate = 0;
  // Thread CPU seconds of the import's phases: the row inserts (extrapolated from the progress
  // call at 99 %), the rest of Apply (index rebuild, change log, commit), the close (checkpoint).
  double rows_cpu_s = 0, index_commit_cpu_s = 0, close_cpu_s = 0;
  int64_t bytes = 0;
  int64_t tiles = 0;
  double tile_p50_ms = 0, tile_p99_ms = 0, landmarks_per_tile = 0;
  double tile_cpu_p50_ms = 0, tile_cpu_p99_ms = 0;
  double bbox_p50_ms = 0, bbox_p99_ms = 0;
};

StatusOr<Row> RunOne(int64_t n, const std::string& dir, int64_t queries, double density,
                     int64_t batch_size, bool tile_order, int64_t page_size, int64_t cache_mib,
                     bool keep) {
  const std::string path = dir + "/bench_" + std::to_string(n) + ".sqlite";
  for (const char* suffix : {"", "-wal", "-shm"}) ::unlink((path + suffix).c_str());
  Row row;
  row.n = n;
  const Area area = AreaFor(n, density);
  {
    MapStoreOptions options;
    options.cache_size_mib = static_cast<int>(cache_mib);
    options.page_size_bytes = static_cast<int>(page_size);
    RL_ASSIGN_OR_RETURN(std::unique_ptr<MapStore> store, OpenMapStore(path, options));
    // Write order: by tile (as `mapctl import` writes a file: WriteParsedMap sorts it), or by
    // landmark number, i.e. random places (each batch then spreads over the whole map).
    std::vector<std::pair<uint64_t, int64_t>> order(static_cast<size_t>(n));
    for (int64_t i = 0; i < n; ++i) {
      uint64_t key = 0;
      if (tile_order) {
        RL_ASSIGN_OR_RETURN(const TileId t, store->tiling().TileFor(Position(i, area)));
        key = t.value();
      }
      order[static_cast<size_t>(i)] = {key, i};
    }
    std::sort(order.begin(), order.end());
    // 0: the whole map in one batch, as `mapctl import` writes into an empty store.
    if (batch_size == 0) batch_size = n;
    double write_s = 0.0, write_cpu_s = 0.0;
    const double p0 = ProcessCpuSeconds();
    double generate_cpu_s = 0.0;  // Building the synthetic landmarks: not the import.
    for (int64_t start = 0; start < n; start += batch_size) {
      EditBatch batch;
      batch.author = "bench-scale";
      const int64_t end = std::min(n, start + batch_size);
      batch.upserts.reserve(static_cast<size_t>(end - start));
      const double g0 = ProcessCpuSeconds();
      for (int64_t k = start; k < end; ++k) {
        batch.upserts.push_back(Synthetic(order[static_cast<size_t>(k)].second, area));
      }
      generate_cpu_s += ProcessCpuSeconds() - g0;
      const auto t0 = Clock::now();
      const double c0 = ThreadCpuSeconds();
      // Progress inside a batch (the one-batch import is one Apply): a line per million, and
      // the CPU time at the last call, which splits the rows from the index rebuild.
      int64_t last_written = 0;
      double last_cpu_s = 0.0;
      const int64_t batch_n = end - start;
      batch.progress_every_upserts = std::max<int64_t>(1, batch_n / 100);
      batch.progress = [&, start](int64_t upserts_written) {
        last_written = upserts_written;
        last_cpu_s = ThreadCpuSeconds() - c0;
        const int64_t done = start + upserts_written;
        if (done % 1000000 != 0) return;
        std::fprintf(stderr, "  %lld/%lld written, not committed (%.0f landmarks/s)\n",
                     static_cast<long long>(done), static_cast<long long>(n),
                     done / (write_s + Seconds(t0, Clock::now())));
      };
      RL_RETURN_IF_ERROR(store->Apply(batch).status());
      const double apply_cpu_s = ThreadCpuSeconds() - c0;
      const double rows_cpu_s =
          last_written > 0 ? last_cpu_s * static_cast<double>(batch_n) / last_written : apply_cpu_s;
      row.rows_cpu_s += rows_cpu_s;
      row.index_commit_cpu_s += apply_cpu_s - rows_cpu_s;
      write_cpu_s += apply_cpu_s;
      write_s += Seconds(t0, Clock::now());
      if (n >= 1000000 && (end % 1000000 == 0 || end == n)) {
        std::fprintf(stderr, "  %lld/%lld written (%.0f landmarks/s)\n", static_cast<long long>(end),
                     static_cast<long long>(n), end / write_s);
      }
    }
    // Closing checkpoints the WAL into the file (and syncs it): part of the import, as
    // `mapctl import` returns only after it.
    const auto t0 = Clock::now();
    const double c0 = ThreadCpuSeconds();
    store.reset();
    row.close_cpu_s = ThreadCpuSeconds() - c0;
    write_cpu_s += row.close_cpu_s;
    write_s += Seconds(t0, Clock::now());
    row.import_s = write_s;
    row.rate = n / write_s;
    row.cpu_rate = n / write_cpu_s;
    row.process_cpu_rate = n / (ProcessCpuSeconds() - p0 - generate_cpu_s);
  }
  row.bytes = FileSize(path) + FileSize(path + "-wal");
  MapStoreOptions ro;
  ro.read_only = true;
  // One reader with a 16 MiB page cache and a 64 MiB mmap window (the figures in
  // mapdb/README.md were measured with these).
  ro.max_read_connections = 1;
  ro.read_cache_total_mib = 16;
  ro.read_mmap_total_mib = 64;
  RL_ASSIGN_OR_RETURN(std::unique_ptr<MapStore> store, OpenMapStore(path, ro));
  RL_ASSIGN_OR_RETURN(const MapInfo info, store->GetMapInfo());
  row.tiles = info.tile_count;
  std::mt19937_64 rng(777);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> tile_ms, tile_cpu_ms, bbox_ms;
  int64_t landmarks = 0;
  const int64_t warmup = std::min<int64_t>(200, queries);
  for (int64_t q = 0; q < warmup + queries; ++q) {
    RL_ASSIGN_OR_RETURN(const TileId id, store->tiling().TileFor(area.At(u(rng), u(rng))));
    const auto t0 = Clock::now();
    const double c0 = ThreadCpuSeconds();
    StatusOr<Tile> tile = store->GetTile(id);
    const double cpu_ms = 1e3 * (ThreadCpuSeconds() - c0);
    const double ms = 1e3 * Seconds(t0, Clock::now());
    if (!tile.ok() && tile.status().code() != Status::Code::kNotFound) return tile.status();
    if (q < warmup) continue;
    tile_ms.push_back(ms);
    tile_cpu_ms.push_back(cpu_ms);
    if (tile.ok()) landmarks += static_cast<int64_t>(tile->landmarks.size());
  }
  for (int64_t q = 0; q < warmup + queries; ++q) {
    const LatLon c = area.At(u(rng), u(rng));
    LandmarkQuery query;  // 200 m x 200 m around c.
    const double h_lat = 100.0 / 111320.0, h_lon = h_lat / std::cos(c.lat_deg * M_PI / 180.0);
    query.bbox = GeoBox{c.lon_deg - h_lon, c.lat_deg - h_lat, c.lon_deg + h_lon, c.lat_deg + h_lat};
    const auto t0 = Clock::now();
    RL_RETURN_IF_ERROR(store->QueryLandmarks(query).status());
    if (q >= warmup) bbox_ms.push_back(1e3 * Seconds(t0, Clock::now()));
  }
  row.tile_p50_ms = Percentile(tile_ms, 0.50);
  row.tile_p99_ms = Percentile(tile_ms, 0.99);
  row.tile_cpu_p50_ms = Percentile(tile_cpu_ms, 0.50);
  row.tile_cpu_p99_ms = Percentile(tile_cpu_ms, 0.99);
  row.landmarks_per_tile = static_cast<double>(landmarks) / std::max<size_t>(1, tile_ms.size());
  row.bbox_p50_ms = Percentile(bbox_ms, 0.50);
  row.bbox_p99_ms = Percentile(bbox_ms, 0.99);
  store.reset();
  if (!keep) {
    for (const char* suffix : {"", "-wal", "-shm"}) ::unlink((path + suffix).c_str());
  }
  return row;
}

}  // namespace

int RunBenchScaleCommand(int argc, const char* const* argv) {
  std::string sizes_text = "1e4,1e5,1e6", dir = "/tmp";
  int64_t queries = 2000, batch_size = 0;
  double density = 1000.0;
  bool keep = false;
  std::string order = "tile";
  int64_t page_size = MapStoreOptions{}.page_size_bytes;
  int64_t cache_mib = 256;
  FlagParser flags("mapctl bench-scale",
                   "Builds synthetic maps (40% poles, 30% trees, 15% corners, 15% walls, uniform "
                   "at a city density over a square in central Germany) of each size, then "
                   "prints: store import rate, bytes per landmark on disk, and the latency of "
                   "GetTile and of a 200 m bbox query on random positions (fresh read-only store, "
                   "one thread).");
  flags.AddString("sizes", &sizes_text, "comma-separated map sizes (landmarks), e.g. 1e4,1e5,1e6,1e7");
  flags.AddString("dir", &dir, "folder for the temporary databases");
  flags.AddInt("queries", &queries, "timed queries per size and kind");
  flags.AddInt("batch-size", &batch_size,
               "landmarks per write transaction; 0: the whole map in one (as mapctl import"
               " writes into an empty map)");
  flags.AddDouble("density-per-km2", &density, "landmarks per square kilometre");
  flags.AddBool("keep", &keep, "keep the databases");
  flags.AddInt("page-size", &page_size, "page size of the new map files, bytes");
  flags.AddInt("cache-mib", &cache_mib, "page cache of the writing connection, MiB");
  flags.AddString("order", &order,
                  "write order: tile (sorted by tile, as mapctl import writes) or random");
  int code = 0;
  if (!ParseFlags(&flags, argc, argv, &code)) return code;
  StatusOr<std::vector<double>> sizes = ParseNumberList(sizes_text, "--sizes", 0);
  if (order != "tile" && order != "random") {
    std::fprintf(stderr, "error: --order must be tile or random, not '%s'\n", order.c_str());
    return 2;
  }
  if (!sizes.ok() || queries < 1 || batch_size < 0 || density <= 0 || cache_mib < 1) {
    std::fprintf(stderr, "error: %s\n",
                 !sizes.ok() ? sizes.status().message().c_str()
                             : "--queries, --density-per-km2 and --cache-mib must be > 0,"
                               " --batch-size >= 0");
    return 2;
  }
  std::printf("| landmarks | import s | landmarks/s | landmarks/CPU-s | bytes/landmark | tiles | landmarks/tile | "
              "GetTile p50 ms | GetTile p99 ms | GetTile CPU p50 ms | GetTile CPU p99 ms | "
              "bbox 200 m p50 ms | bbox p99 ms | rows CPU-s | index+commit CPU-s | close CPU-s | "
              "landmarks/process-CPU-s |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::fflush(stdout);
  for (double s : sizes.value()) {
    const int64_t n = static_cast<int64_t>(std::llround(s));
    if (n < 1) {
      std::fprintf(stderr, "error: --sizes: %g is not a positive size\n", s);
      return 2;
    }
    StatusOr<Row> r = RunOne(n, dir, queries, density, batch_size, order == "tile", page_size,
                                cache_mib, keep);
    if (!r.ok()) {
      std::fprintf(stderr, "error: size %lld: %s\n", static_cast<long long>(n), r.status().ToString().c_str());
      return 1;
    }
    std::printf("| %lld | %.2f | %.0f | %.0f | %.0f | %lld | %.1f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f "
                "| %.2f | %.2f | %.2f | %.0f |\n",
                static_cast<long long>(r->n), r->import_s, r->rate, r->cpu_rate,
                static_cast<double>(r->bytes) / r->n, static_cast<long long>(r->tiles),
                r->landmarks_per_tile, r->tile_p50_ms, r->tile_p99_ms, r->tile_cpu_p50_ms,
                r->tile_cpu_p99_ms, r->bbox_p50_ms, r->bbox_p99_ms, r->rows_cpu_s,
                r->index_commit_cpu_s, r->close_cpu_s, r->process_cpu_rate);
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace rl::mapdb::tools
