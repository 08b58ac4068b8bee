# localizer/app end to end: drivesim, mapctl, mapserver and localizer as real processes.
if(TARGET rl_server_test_helpers AND TARGET rl_eval)
  rl_add_test(app_run_http_map_test
    SOURCES run_http_map_test.cc
    LIBS rl_server_test_helpers rl_eval rl_io rl_mapdb rl_test_helpers)
  add_dependencies(app_run_http_map_test localizer mapserver mapctl drivesim)
endif()
if(TARGET rl_client AND TARGET rl_mapdb)
  # The reporter is compiled into the localizer binary; the test builds its one source file.
  rl_add_test(app_observation_reporter_test
    SOURCES observation_reporter_test.cc ${CMAKE_SOURCE_DIR}/localizer/app/run_observations.cc
    LIBS rl_client rl_mapdb rl_slam rl_common)
endif()
if(TARGET rl_client AND TARGET rl_mapdb)
  rl_add_test(app_observation_map_prior_test
    SOURCES observation_map_prior_test.cc ${CMAKE_SOURCE_DIR}/localizer/app/run_observations.cc
    LIBS rl_client rl_mapdb rl_slam rl_common)
  rl_add_test(app_observation_free_space_test
    SOURCES observation_free_space_test.cc ${CMAKE_SOURCE_DIR}/localizer/app/run_observations.cc
    LIBS rl_client rl_mapdb rl_slam rl_common)
  # The MRCLAM fleet experiment (deploy/experiments/mrclam_merge.sh) on the real drives.
  rl_add_test(app_mrclam_merge_test
    SOURCES mrclam_merge_test.cc
    LIBS rl_experiment_test_helpers)
  add_dependencies(app_mrclam_merge_test localizer mapserver mapctl)
endif()
if(TARGET rl_test_helpers)
  # The fleet experiment on simulated drives (deploy/experiments/fleet.sh), short version.
  rl_add_test(app_fleet_experiment_test
    SOURCES fleet_experiment_test.cc
    LIBS rl_experiment_test_helpers)
  add_dependencies(app_fleet_experiment_test localizer mapserver mapctl drivesim)
endif()
# Drift against a reference and distance to GNSS (localizer eval), compiled from their sources.
rl_add_test(app_trajectory_drift_test
  SOURCES trajectory_drift_test.cc ${CMAKE_SOURCE_DIR}/localizer/app/trajectory_drift.cc
    ${CMAKE_SOURCE_DIR}/localizer/app/gnss_distance.cc
  LIBS rl_common)
# The inputs of `localizer run` (run_inputs.cc) on a short simulated drive.
rl_add_test(app_run_inputs_test
  SOURCES run_inputs_test.cc ${CMAKE_SOURCE_DIR}/localizer/app/run_inputs.cc
    ${CMAKE_SOURCE_DIR}/localizer/app/registration_calibration.cc
  LIBS rl_radar rl_eval rl_io rl_slam rl_test_helpers rl_common)
add_dependencies(app_run_inputs_test drivesim localizer)
