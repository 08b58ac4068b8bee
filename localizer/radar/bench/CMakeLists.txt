# Benchmarks of the radar odometry (Google Benchmark). The scenes come from the test helpers.
find_package(benchmark QUIET)
if(benchmark_FOUND AND RL_BUILD_TESTS)
  add_executable(radar_odometry_bench ego_motion_bench.cc)
  target_link_libraries(radar_odometry_bench PRIVATE rl_radar rl_radar_scene_helpers
                        benchmark::benchmark)
endif()
