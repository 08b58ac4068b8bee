# server: the map API over HTTP. rl_server holds the handlers, router, metrics and logging and
# never sees the HTTP library; rl_server_http is the one adapter file that does, so an
# #include <httplib.h> anywhere else in server/ fails to link.
add_library(rl_server
  http_types.cc
  router.cc
  query_params.cc
  responses.cc
  log.cc
  metrics.cc
  tile_cache.cc
  map_service.cc
  handlers/get_tile.cc
  handlers/list_tiles.cc
  handlers/tile_changes.cc
  handlers/landmarks.cc
  handlers/map_info.cc
  handlers/healthz.cc
  handlers/metrics.cc
  auth.cc
  handlers/observations.cc
  handlers/review.cc
  handlers/static_files.cc
  handlers/review_service.cc
)
target_include_directories(rl_server PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rl_server PUBLIC rl_common rl_mapdb rl_proto protobuf::libprotobuf
                      Threads::Threads)

add_library(rl_server_http http_server.cc)
target_link_libraries(rl_server_http PUBLIC rl_server PRIVATE PkgConfig::HTTPLIB)

add_subdirectory(app)

# Inputs of server/bench/ingest_bench.sh (a map, tokens, tile ids, an observation batch).
add_executable(fleet_bench_fixture bench/fleet_bench_fixture.cc)
target_link_libraries(fleet_bench_fixture PRIVATE rl_mapdb)
