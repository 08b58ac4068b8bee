rl_add_test(io_real_drives_test
  SOURCES real_drives_test.cc
  LIBS rl_io rl_drive_log_test_helpers rl_test_helpers GTest::gmock)
rl_add_test(io_round_trip_test
  SOURCES round_trip_test.cc
  LIBS rl_io rl_drive_log_test_helpers rl_test_helpers GTest::gmock)
rl_add_test(io_broken_files_test
  SOURCES broken_files_test.cc
  LIBS rl_io rl_drive_log_test_helpers rl_test_helpers GTest::gmock)
rl_add_test(io_drive_info_test
  SOURCES drive_info_test.cc
  LIBS rl_io rl_drive_log_test_helpers rl_test_helpers GTest::gmock)
rl_add_test(io_drive_validation_test
  SOURCES drive_validation_test.cc
  LIBS rl_io rl_drive_log_test_helpers rl_test_helpers GTest::gmock)
# The command test runs the real `localizer validate-drive`.
if(TARGET localizer)
  add_dependencies(io_drive_validation_test localizer)
  target_compile_definitions(io_drive_validation_test PRIVATE RL_IO_HAVE_LOCALIZER_BINARY)
endif()
