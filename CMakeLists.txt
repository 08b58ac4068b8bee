cmake_minimum_required(VERSION 3.22)
project(radarloc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(RL_WERROR "Treat compiler warnings as errors" OFF)
option(RL_BUILD_TESTS "Build the test suite" ON)
option(RL_BUILD_BENCHMARKS "Build the benchmarks" ON)

add_compile_options(-Wall -Wextra)
if(RL_WERROR)
  add_compile_options(-Werror)
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(SQLite3 REQUIRED)
find_package(Protobuf REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PROJ REQUIRED IMPORTED_TARGET proj)
find_package(Ceres REQUIRED)
find_package(CGAL REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)  # Debian ships a .pc, no CMake config

# Source and data paths compiled into tests and tools.
set(RL_SOURCE_DIR ${CMAKE_SOURCE_DIR})
set(RL_SHARED_DATA_DIR ${CMAKE_SOURCE_DIR}/../shared/data CACHE PATH
    "Folder with the third-party data (drives, maps); optional")

add_subdirectory(common)
add_subdirectory(proto)
add_subdirectory(mapdb)
add_subdirectory(server)
add_subdirectory(localizer)

if(RL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
