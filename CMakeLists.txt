cmake_minimum_required(VERSION 3.25)
project(rinskit VERSION 0.1.0 LANGUAGES CXX)

set(RINSKIT_MASTER_PROJECT OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(RINSKIT_MASTER_PROJECT ON)
endif()
option(RINSKIT_BUILD_TESTS "Build the unit tests" ${RINSKIT_MASTER_PROJECT})
option(RINSKIT_BUILD_BENCH "Build the benchmarks" ${RINSKIT_MASTER_PROJECT})

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
find_program(RINSKIT_CCACHE ccache)
if(RINSKIT_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${RINSKIT_CCACHE})
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)

include(cmake/rinskit_helpers.cmake)
include(cmake/embed_data.cmake)

# Core library: maths, models, estimation. No file IO, no printing.
file(GLOB_RECURSE RINSKIT_CORE_SOURCES CONFIGURE_DEPENDS
  src/math/*.cpp src/earth/*.cpp src/rotation/*.cpp src/imu/*.cpp src/nav/*.cpp
  src/filter/*.cpp src/calib/*.cpp src/analysis/*.cpp src/synthesis/*.cpp)
add_library(rinskit STATIC ${RINSKIT_CORE_SOURCES})
add_library(rinskit::rinskit ALIAS rinskit)
target_include_directories(rinskit PUBLIC include)
target_compile_features(rinskit PUBLIC cxx_std_20)
target_link_libraries(rinskit PUBLIC Eigen3::Eigen fmt::fmt)
rinskit_warnings(rinskit)

# IO library: configuration files, IMU logs, writers. Knows every value type.
file(GLOB_RECURSE RINSKIT_IO_SOURCES CONFIGURE_DEPENDS src/io/*.cpp)
rinskit_embed_data(RINSKIT_EMBEDDED_SOURCE)
add_library(rinskit_io STATIC ${RINSKIT_IO_SOURCES} ${RINSKIT_EMBEDDED_SOURCE})
add_library(rinskit::io ALIAS rinskit_io)
target_link_libraries(rinskit_io PUBLIC rinskit PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
rinskit_warnings(rinskit_io)

# The command-line tool.
file(GLOB RINSKIT_APP_SOURCES CONFIGURE_DEPENDS apps/rinskit/*.cpp)
add_executable(rinskit_cli ${RINSKIT_APP_SOURCES})
set_target_properties(rinskit_cli PROPERTIES OUTPUT_NAME rinskit)
target_link_libraries(rinskit_cli PRIVATE rinskit_io CLI11::CLI11 nlohmann_json::nlohmann_json)
rinskit_warnings(rinskit_cli)

if(RINSKIT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(RINSKIT_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
