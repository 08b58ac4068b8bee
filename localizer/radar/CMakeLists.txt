# localizer/radar: pure radar processing (odometry after Kellner, calibration, features).
# Sees rl_common, Eigen, Ceres and CGAL only: no files, clocks, logging or printing.
add_library(rl_radar
  # Odometry (Sec. III-B) and calibration.
  odr.cc
  ego_motion.cc
  ego_motion_tracker.cc
  calibration.cc
  wheel_reference.cc
  calibration_json.cc
  scan_registration.cc
  # Landmark features (Sec. III-C): aggregation, OPTICS, line MSAC.
  aggregation.cc
  optics.cc
  optics_kd_tree.cc
  line_msac.cc
  features.cc
  features_corners.cc
)
target_include_directories(rl_radar PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rl_radar PUBLIC rl_common Eigen3::Eigen Ceres::ceres CGAL::CGAL)

if(RL_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
