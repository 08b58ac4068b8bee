# Google Benchmark of the graph update (uses the synthetic scenes of tests/helpers).
if(RL_BUILD_TESTS)
  add_executable(slam_bench graph_update_bench.cc)
  target_link_libraries(slam_bench PRIVATE rl_slam rl_slam_test_scenes benchmark::benchmark)
endif()
