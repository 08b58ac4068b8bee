# common: geometry, time, ids, status, geodesy, landmark classes, JSON, flags, the landmark-map
# GeoJSON model. Pure (no files, no clocks); sees Eigen and PROJ only.
add_library(rl_common
  status.cc
  geodesy.cc
  landmark_class.cc
  drive_data.cc
  json.cc
  flags.cc
  landmark_map.cc
)
target_include_directories(rl_common PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rl_common PUBLIC Eigen3::Eigen PRIVATE PkgConfig::PROJ)
