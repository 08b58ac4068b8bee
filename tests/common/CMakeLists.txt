rl_add_test(common_test
  SOURCES se2_test.cc status_test.cc geodesy_test.cc landmark_class_test.cc
    json_test.cc flags_test.cc landmark_map_test.cc
  LIBS rl_common rl_test_helpers)
