rl_add_test(io_real_drives_test
  SOURCES real_drives_test.cc
  LIBS rl_io rl_drive_log_test_helpers rl_test_helpers)
