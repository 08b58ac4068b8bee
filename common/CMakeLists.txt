# common: geometry, time, ids, status, geodesy, landmark classes. Sees Eigen and PROJ only.
add_library(rl_common
  status.cc
  geodesy.cc
  landmark_class.cc
  drive_data.cc
)
target_include_directories(rl_common PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rl_common PUBLIC Eigen3::Eigen PRIVATE PkgConfig::PROJ)
