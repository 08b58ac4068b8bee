rl_add_test(client_observation_uploader_test
  SOURCES observation_uploader_test.cc
  LIBS rl_client rl_test_helpers)
if(TARGET rl_server_test_helpers)
  rl_add_test(client_tile_client_test
    SOURCES tile_client_test.cc
    LIBS rl_client rl_server_test_helpers rl_mapdb rl_test_helpers)
endif()
