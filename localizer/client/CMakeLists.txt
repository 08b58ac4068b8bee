# localizer/client: the vehicle's map tile client (HTTP, disk cache). I/O module.
add_library(rl_client
  http_transport.cc
  tile_cache.cc
  tile_client.cc
  observation_uploader.cc
)
target_include_directories(rl_client PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rl_client PUBLIC rl_common rl_proto Threads::Threads PRIVATE PkgConfig::HTTPLIB)
