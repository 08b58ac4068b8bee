# drivesim: the simulator's command (reads worlds, writes drive logs through rl_io).
add_executable(drivesim
  drivesim_main.cc
  generate_command.cc
  make_world_command.cc
  world_sources.cc
  drive_writer.cc
  compare_command.cc
  svg_plot.cc
)
target_link_libraries(drivesim PRIVATE rl_sim rl_io rl_common)
target_compile_definitions(drivesim PRIVATE
  RL_SIM_DATA_DIR="${CMAKE_SOURCE_DIR}/localizer/sim/data"
  RL_SHARED_DATA_DIR="${RL_SHARED_DATA_DIR}")
