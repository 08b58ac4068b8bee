# Test helpers: temporary folders, data locations.
add_library(rl_test_helpers test_paths.cc)
target_include_directories(rl_test_helpers PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_definitions(rl_test_helpers PRIVATE
  RL_SOURCE_DIR="${RL_SOURCE_DIR}"
  RL_SHARED_DATA_DIR="${RL_SHARED_DATA_DIR}"
  RL_BINARY_DIR="${CMAKE_BINARY_DIR}")
target_link_libraries(rl_test_helpers PUBLIC GTest::gtest)

# Radar feature scenes (OPTICS, line MSAC, features) and the python reference runner.
add_library(rl_feature_scene_helpers feature_scene.cc)
target_link_libraries(rl_feature_scene_helpers PUBLIC rl_test_helpers Eigen3::Eigen)
# The scikit-learn OPTICS comparison (needs rl_radar).
if(TARGET rl_radar)
  add_library(rl_feature_sklearn_helpers feature_scene_sklearn.cc)
  target_link_libraries(rl_feature_sklearn_helpers PUBLIC rl_feature_scene_helpers rl_radar GTest::gtest)
endif()

# Small hand-written drive logs (drive-log I/O tests; usable by every module that reads drives).
add_library(rl_drive_log_test_helpers drive_log_fixtures.cc)
target_link_libraries(rl_drive_log_test_helpers PUBLIC rl_test_helpers rl_common)

# Map server tests: synthetic SQLite maps, an in-process server, the mapserver binary as a child.
add_library(rl_server_test_helpers server_test_map.cc server_harness.cc)
target_link_libraries(rl_server_test_helpers PUBLIC
  rl_test_helpers rl_server rl_server_http rl_mapdb PkgConfig::HTTPLIB)

# Synthetic drives for the slam tests and benchmarks (no gtest inside).
if(TARGET rl_slam)
  add_library(rl_slam_test_scenes slam_scenes.cc)
  target_include_directories(rl_slam_test_scenes PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(rl_slam_test_scenes PUBLIC rl_slam rl_common)
endif()

# Synthetic radar scenes with known ego-motion (odometry/calibration tests and benchmarks).
if(TARGET rl_radar)
  add_library(rl_radar_scene_helpers radar_scene.cc)
  target_include_directories(rl_radar_scene_helpers PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(rl_radar_scene_helpers PUBLIC rl_radar rl_common)
endif()

# Map store tests: landmark builders, temporary SQLite stores, random edit sequences.
add_library(rl_mapdb_test_helpers mapdb_fixtures.cc)
target_link_libraries(rl_mapdb_test_helpers PUBLIC rl_test_helpers rl_mapdb GTest::gtest)

# Simulator tests: small hand-made worlds, running the drivesim binary.
if(TARGET rl_sim)
  add_library(rl_sim_test_helpers sim_scenes.cc)
  target_include_directories(rl_sim_test_helpers PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(rl_sim_test_helpers PUBLIC rl_sim rl_test_helpers rl_common)
endif()

# Fleet tests: maps with known landmarks, observation batches, the fleet endpoints on loopback.
add_library(rl_fleet_test_helpers fleet_harness.cc)
target_link_libraries(rl_fleet_test_helpers PUBLIC
  rl_test_helpers rl_server rl_server_http rl_mapdb PkgConfig::HTTPLIB)

# Experiment scripts (deploy/experiments/*.sh) run from a test, their summary.json read back.
add_library(rl_experiment_test_helpers experiment_runner.cc)
target_link_libraries(rl_experiment_test_helpers PUBLIC rl_test_helpers rl_common)
