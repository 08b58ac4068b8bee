# slam: the sliding-window graph on Ceres, factors, marginalisation, association, the localizer.
# Pure: sees rl_common, Eigen, Ceres and CGAL only.
add_library(rl_slam
  slam_types.cc
  factors.cc
  marginalization.cc
  map_index.cc
  association.cc
  motion_integrator.cc
  rigid_alignment.cc
  map_alignment.cc
  map_consensus.cc
  landmark_grid.cc
  sliding_window_graph.cc
  graph_localizer.cc
  graph_localizer_association.cc
  graph_localizer_init.cc
)
target_include_directories(rl_slam PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rl_slam PUBLIC rl_common Eigen3::Eigen Ceres::ceres PRIVATE CGAL::CGAL)

if(RL_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
