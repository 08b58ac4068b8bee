rl_add_test(sim_radar_model_test
  SOURCES radar_model_test.cc
  LIBS rl_sim rl_sim_test_helpers)
rl_add_test(sim_motion_test
  SOURCES motion_test.cc
  LIBS rl_sim rl_sim_test_helpers)
rl_add_test(sim_drivesim_test
  SOURCES drivesim_test.cc
  LIBS rl_sim rl_io rl_sim_test_helpers rl_test_helpers)
add_dependencies(sim_drivesim_test drivesim)
rl_add_test(sim_realism_test
  SOURCES realism_test.cc
  LIBS rl_sim rl_io rl_sim_test_helpers rl_test_helpers)
add_dependencies(sim_realism_test drivesim)
rl_add_test(sim_world_seed_test
  SOURCES world_seed_test.cc
  LIBS rl_sim_test_helpers rl_test_helpers)
add_dependencies(sim_world_seed_test drivesim)
