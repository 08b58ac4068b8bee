# localizer/app: the command-line entry points; the only place in localizer/ that reads flags.
# Each subcommand is one file; add it with rl_localizer_command(NAME FILE LIBS...), which also
# defines RL_HAVE_CMD_<NAME> so that commands.cc lists it.
add_executable(localizer localizer_main.cc commands.cc command_flags.cc)
target_link_libraries(localizer PRIVATE rl_common)

function(rl_localizer_command name file)
  string(TOUPPER ${name} upper)
  string(REPLACE "-" "_" upper ${upper})
  target_sources(localizer PRIVATE ${file})
  target_compile_definitions(localizer PRIVATE RL_HAVE_CMD_${upper})
  target_link_libraries(localizer PRIVATE ${ARGN})
endfunction()

# Subcommands (one line each):
rl_localizer_command(validate-drive cmd_validate_drive.cc rl_io)
rl_localizer_command(features cmd_features.cc rl_radar rl_eval rl_io)
rl_localizer_command(eval-features cmd_eval_features.cc rl_eval rl_io)
rl_localizer_command(run cmd_run.cc rl_slam rl_radar rl_eval rl_io rl_mapdb rl_client)
target_sources(localizer PRIVATE run_inputs.cc registration_calibration.cc run_map.cc run_outputs.cc run_http_map.cc run_observations.cc run_fleet.cc)
rl_localizer_command(eval cmd_eval.cc rl_eval rl_io)
target_sources(localizer PRIVATE trajectory_drift.cc gnss_distance.cc)
rl_localizer_command(odometry cmd_odometry.cc rl_radar rl_eval rl_io)
rl_localizer_command(calibrate cmd_calibrate.cc rl_radar rl_eval rl_io)
rl_localizer_command(eval-odometry cmd_eval_odometry.cc rl_eval rl_io)
