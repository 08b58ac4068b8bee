# mapdb: the landmark map model, tiling, the MapStore interface and its SQLite implementation,
# import and export. Sees common, the wire API (rl_proto) and SQLite.
add_library(rl_mapdb
  landmark.cc
  landmark_proto.cc
  tiling.cc
  map_store.cc
  sqlite_db.cc
  sqlite_schema.cc
  sqlite_landmark_row.cc
  sqlite_map_store.cc
  sqlite_map_store_internal.cc
  sqlite_map_store_write.cc
  xml_stream.cc
  osm_xml.cc
  osm_rules.cc
  import.cc
  import_osm_geojson.cc
  chunked_input.cc
  geojson_stream.cc
  import_osm_xml.cc
  export_geojson.cc
  observation_store.cc
  merge_math.cc
  merge.cc
  merge_candidates.cc
  merge_landmarks.cc
  merge_queries.cc
  review_rows.cc
  review_store.cc
)
target_include_directories(rl_mapdb PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rl_mapdb
  PUBLIC rl_common rl_proto
  PRIVATE SQLite::SQLite3 Threads::Threads)

# mapctl: import, export, stats, migrate, bench-scale.
add_executable(mapctl
  tools/mapctl_main.cc
  tools/cmd_import.cc
  tools/cmd_export.cc
  tools/cmd_stats.cc
  tools/cmd_migrate.cc
  tools/cmd_bench_scale.cc
  tools/cmd_merge.cc
)
target_link_libraries(mapctl PRIVATE rl_mapdb)
