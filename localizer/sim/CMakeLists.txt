# localizer/sim: the drive simulator core (pure: worlds, motion, sensor models; no file I/O).
add_library(rl_sim
  spatial_index.cc
  scene.cc
  route.cc
  trajectory.cc
  traffic.cc
  vehicle.cc
  radar_model.cc
  other_sensors.cc
  prior_map.cc
  world_osm.cc
  world_terminal.cc
  world_lanelet.cc
  drive_simulator.cc
  realism.cc
)
target_include_directories(rl_sim PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rl_sim PUBLIC rl_common Eigen3::Eigen)

add_subdirectory(app)
