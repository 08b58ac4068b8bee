# localizer/io: reader and writer of the drive-log format rl-drive/1 (drive.json + CSV streams).
add_library(rl_io
  csv_reader.cc
  csv_writer.cc
  field_codecs.cc
  stream_formats.cc
  output_formats.cc
  stream_io.cc
  drive_info_io.cc
  drive_log.cc
  drive_validation.cc
)
target_include_directories(rl_io PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(rl_io PUBLIC rl_common Eigen3::Eigen)

# Read/write throughput on a real drive (Google Benchmark): build/bin/io_bench.
if(RL_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_executable(io_bench bench/io_bench.cc)
    target_link_libraries(io_bench PRIVATE rl_io benchmark::benchmark)
    target_compile_definitions(io_bench PRIVATE RL_SHARED_DATA_DIR="${RL_SHARED_DATA_DIR}")
  endif()
endif()
