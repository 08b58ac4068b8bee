# Benchmarks of the radar odometry (Google Benchmark). The scenes come from the test helpers.
find_package(benchmark QUIET)
if(benchmark_FOUND AND RL_BUILD_TESTS)
  add_executable(radar_odometry_bench ego_motion_bench.cc)
  target_link_libraries(radar_odometry_bench PRIVATE rl_radar rl_radar_scene_helpers
                        benchmark::benchmark)
endif()

# Radar landmark features (OPTICS, line MSAC) on a real aggregated window, beside scikit-learn.
if(benchmark_FOUND)
  add_executable(features_bench features_bench.cc)
  target_link_libraries(features_bench PRIVATE rl_radar rl_io benchmark::benchmark)
  target_compile_definitions(features_bench PRIVATE
    RL_SOURCE_DIR="${RL_SOURCE_DIR}" RL_SHARED_DATA_DIR="${RL_SHARED_DATA_DIR}")
endif()
