# Map server: pure parts, handlers over a real SQLite store, the HTTP transport through real
# sockets, and the mapserver binary as a child process.
rl_add_test(server_router_test SOURCES router_test.cc query_params_test.cc metrics_test.cc
            LIBS rl_server)
rl_add_test(server_handlers_test SOURCES handlers_test.cc LIBS rl_server_test_helpers)
rl_add_test(server_http_test SOURCES http_server_test.cc tile_changes_http_test.cc
            LIBS rl_server_test_helpers)
rl_add_test(server_process_test SOURCES mapserver_process_test.cc LIBS rl_server_test_helpers)
add_dependencies(server_process_test mapserver)
# Fleet endpoints: observation upload, review API, the web page, a mapserver killed during ingest.
rl_add_test(server_observations_test SOURCES observations_test.cc
            LIBS rl_fleet_test_helpers rl_mapdb_test_helpers)
rl_add_test(server_review_test SOURCES review_test.cc
            LIBS rl_fleet_test_helpers rl_mapdb_test_helpers)
rl_add_test(server_kill_ingest_test SOURCES kill_ingest_test.cc
            LIBS rl_fleet_test_helpers rl_server_test_helpers rl_mapdb_test_helpers SQLite::SQLite3)
add_dependencies(server_kill_ingest_test mapserver)
