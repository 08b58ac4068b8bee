# localizer/io: reader and writer of the drive-log format rl-drive/1 (drive.json + CSV streams).
add_library(rl_io
  csv_reader.cc
  csv_writer.cc
  stream_formats.cc
  stream_io.cc
  drive_info_io.cc
  drive_log.cc
)
target_include_directories(rl_io PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rl_io PUBLIC rl_common Eigen3::Eigen)
