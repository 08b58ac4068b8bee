# Test helpers: temporary folders, data locations.
add_library(rl_test_helpers test_paths.cc)
target_include_directories(rl_test_helpers PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_definitions(rl_test_helpers PRIVATE
  RL_SOURCE_DIR="${RL_SOURCE_DIR}"
  RL_SHARED_DATA_DIR="${RL_SHARED_DATA_DIR}"
  RL_BINARY_DIR="${CMAKE_BINARY_DIR}")
target_link_libraries(rl_test_helpers PUBLIC GTest::gtest)

# Small hand-written drive logs (drive-log I/O tests; usable by every module that reads drives).
add_library(rl_drive_log_test_helpers drive_log_fixtures.cc)
target_link_libraries(rl_drive_log_test_helpers PUBLIC rl_test_helpers rl_common)

# Radar feature scenes (OPTICS, line MSAC, features) and the python reference runner.
add_library(rl_feature_scene_helpers feature_scene.cc)
target_link_libraries(rl_feature_scene_helpers PUBLIC rl_test_helpers Eigen3::Eigen)
# The scikit-learn OPTICS comparison (needs rl_radar).
if(TARGET rl_radar)
  add_library(rl_feature_sklearn_helpers feature_scene_sklearn.cc)
  target_link_libraries(rl_feature_sklearn_helpers PUBLIC rl_feature_scene_helpers rl_radar GTest::gtest)
endif()
