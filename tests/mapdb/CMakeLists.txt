rl_add_test(mapdb_tiling_test SOURCES tiling_test.cc LIBS rl_mapdb)
rl_add_test(mapdb_landmark_proto_test SOURCES landmark_proto_test.cc LIBS rl_mapdb_test_helpers)
rl_add_test(mapdb_sqlite_map_store_test SOURCES sqlite_map_store_test.cc
            LIBS rl_mapdb_test_helpers SQLite::SQLite3 Threads::Threads)
rl_add_test(mapdb_tile_changes_test SOURCES tile_changes_test.cc LIBS rl_mapdb_test_helpers)
rl_add_test(mapdb_import_test SOURCES import_test.cc LIBS rl_mapdb_test_helpers)
rl_add_test(mapdb_geojson_stream_test SOURCES geojson_stream_test.cc LIBS rl_mapdb_test_helpers)
rl_add_test(mapdb_xml_stream_test SOURCES xml_stream_test.cc LIBS rl_mapdb_test_helpers)
rl_add_test(mapdb_bulk_load_test SOURCES bulk_load_test.cc LIBS rl_mapdb_test_helpers)
rl_add_test(mapdb_mapctl_test SOURCES mapctl_test.cc LIBS rl_test_helpers)
add_dependencies(mapdb_mapctl_test mapctl)
rl_add_test(mapdb_merge_test SOURCES merge_test.cc
            LIBS rl_fleet_test_helpers rl_mapdb_test_helpers)
add_dependencies(mapdb_merge_test mapctl)
rl_add_test(mapdb_merge_move_test SOURCES merge_move_test.cc
            LIBS rl_fleet_test_helpers rl_mapdb_test_helpers)
rl_add_test(mapdb_merge_candidate_class_test SOURCES merge_candidate_class_test.cc
            LIBS rl_fleet_test_helpers rl_mapdb_test_helpers)
rl_add_test(mapdb_sqlite_clustered_store_test SOURCES sqlite_clustered_store_test.cc
            LIBS rl_mapdb_test_helpers SQLite::SQLite3)
