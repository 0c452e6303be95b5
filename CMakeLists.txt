cmake_minimum_required(VERSION 3.25)
project(rinskit VERSION 0.2.0 LANGUAGES CXX)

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
  # Debug information names the source folder; mapped to ".", a clone in another folder can hit
  # the cache too (with CCACHE_NOHASHDIR=1, as scripts/sanitize.sh and scripts/fuzz.sh set).
  add_compile_options("$<$<CONFIG:Debug>:-fdebug-prefix-map=${PROJECT_SOURCE_DIR}=.>")
endif()

# Sanitizers over every target (scripts/test.sh builds a Debug tree with
# address,undefined,float-cast-overflow and runs the whole suite in it). -O1 keeps the run short;
# a Debug build keeps its asserts.
set(RINSKIT_SANITIZE "" CACHE STRING "Sanitizers to build everything with, e.g. address,undefined (empty: none)")
if(RINSKIT_SANITIZE)
  add_compile_options(-fsanitize=${RINSKIT_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer -O1)
  add_link_options(-fsanitize=${RINSKIT_SANITIZE})
endif()
# libFuzzer targets (clang only; fuzz/CMakeLists.txt, scripts/fuzz.sh). libFuzzer's coverage
# (-fsanitize=fuzzer-no-link) goes on the readers, parsers and studies that the targets run
# (rinskit_io, rinskit_pipeline) and on the targets, not on the numeric core, the CLI or the
# tests: the sanitized suite runs in the same tree (scripts/asan-build.sh), and with coverage on
# every target its tests ran 2.1 to 2.3 times as long (docs/robustness.md, "CI time").
option(RINSKIT_BUILD_FUZZ "Build the libFuzzer targets of fuzz/ (clang)" OFF)
function(rinskit_fuzz_coverage target)
  if(RINSKIT_BUILD_FUZZ)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
# Portable SIMD for the strapdown lanes of a navigation Monte Carlo (nav/strapdown_bank.hpp).
find_package(xsimd 8 REQUIRED)
# Static libraries that the Python module links too are position-independent.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

include(cmake/rinskit_helpers.cmake)
include(cmake/embed_data.cmake)

# Core library: maths, models, estimation. No file IO, no printing.
file(GLOB_RECURSE RINSKIT_CORE_SOURCES CONFIGURE_DEPENDS
  src/math/*.cpp src/earth/*.cpp src/rotation/*.cpp src/imu/*.cpp src/nav/*.cpp
  src/filter/*.cpp src/calib/*.cpp src/analysis/*.cpp src/synthesis/*.cpp
  src/noise/*.cpp src/traj/*.cpp src/aid/*.cpp)
add_library(rinskit STATIC ${RINSKIT_CORE_SOURCES})
add_library(rinskit::rinskit ALIAS rinskit)
# The version constant (rinskit/version.hpp), generated from project(VERSION) above.
configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/generated/include/rinskit/version.hpp @ONLY)
target_include_directories(rinskit PUBLIC include $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated/include>)
target_compile_features(rinskit PUBLIC cxx_std_20)
target_link_libraries(rinskit PUBLIC Eigen3::Eigen fmt::fmt)
# xsimd's headers only (its CMake target also asks to link xtl, which rinskit does not use).
target_include_directories(rinskit PRIVATE $<TARGET_PROPERTY:xsimd,INTERFACE_INCLUDE_DIRECTORIES>)
rinskit_warnings(rinskit)
# The strapdown lanes (src/nav/strapdown_bank.cpp) and the filters' ordered sums
# (rinskit/math/ordered_sums.hpp), one unit per instruction set, each compiled for it and chosen at run
# time. -ffp-contract=off: no multiply and add may fuse, so that every lane rounds as the scalar
# code does (bit for bit, tested).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  # GCC 12's AVX-512 shift intrinsics warn of their own undefined start value (-Wmaybe-uninitialized).
  set(RINSKIT_AVX512_QUIET "")
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    set(RINSKIT_AVX512_QUIET "-Wno-maybe-uninitialized")
  endif()
  set_source_files_properties(src/math/ordered_sums.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
  set_source_files_properties(src/math/ordered_sums_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-ffp-contract=off")
  set_source_files_properties(src/math/ordered_sums_avx512.cpp PROPERTIES COMPILE_OPTIONS
                              "-mavx512f;-ffp-contract=off;${RINSKIT_AVX512_QUIET}")
  set_source_files_properties(src/nav/strapdown_bank_sse2.cpp PROPERTIES COMPILE_OPTIONS "-msse2;-ffp-contract=off")
  set_source_files_properties(src/nav/strapdown_bank_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-ffp-contract=off")
  set_source_files_properties(src/nav/strapdown_bank_avx512.cpp PROPERTIES COMPILE_OPTIONS
                              "-mavx512f;-mavx512dq;-ffp-contract=off;${RINSKIT_AVX512_QUIET}")
endif()

# IO library: configuration files, IMU logs, writers. Knows every value type.
file(GLOB_RECURSE RINSKIT_IO_SOURCES CONFIGURE_DEPENDS src/io/*.cpp)
rinskit_embed_data(RINSKIT_EMBEDDED_SOURCE)
add_library(rinskit_io STATIC ${RINSKIT_IO_SOURCES} ${RINSKIT_EMBEDDED_SOURCE})
add_library(rinskit::io ALIAS rinskit_io)
rinskit_fuzz_coverage(rinskit_io)
target_link_libraries(rinskit_io PUBLIC rinskit PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
rinskit_warnings(rinskit_io)

# Pipelines and studies: the stages run end to end (align a window of a log, navigate it, a
# simulated run, a study of many jobs) and every result as JSON. Reads and writes files.
file(GLOB_RECURSE RINSKIT_PIPELINE_SOURCES CONFIGURE_DEPENDS src/pipeline/*.cpp src/study/*.cpp)
add_library(rinskit_pipeline STATIC ${RINSKIT_PIPELINE_SOURCES})
add_library(rinskit::pipeline ALIAS rinskit_pipeline)
rinskit_fuzz_coverage(rinskit_pipeline)
target_link_libraries(rinskit_pipeline PUBLIC rinskit_io nlohmann_json::nlohmann_json PRIVATE tomlplusplus::tomlplusplus)
target_compile_definitions(rinskit_pipeline PRIVATE RINSKIT_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
rinskit_warnings(rinskit_pipeline)

# The command-line tool.
file(GLOB RINSKIT_APP_SOURCES CONFIGURE_DEPENDS apps/rinskit/*.cpp)
add_executable(rinskit_cli ${RINSKIT_APP_SOURCES})
set_target_properties(rinskit_cli PROPERTIES OUTPUT_NAME rinskit)
target_link_libraries(rinskit_cli PRIVATE rinskit_pipeline CLI11::CLI11 nlohmann_json::nlohmann_json)
rinskit_warnings(rinskit_cli)
# The study's report and its Dask runner are Python: Debian's interpreter, named explicitly (the
# first python3 on PATH may be another one, without numpy).
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter for the module, the report and Dask")
find_package(Python3 COMPONENTS Interpreter)
target_compile_definitions(rinskit_cli PRIVATE RINSKIT_PYTHON="${Python3_EXECUTABLE}"
                                               RINSKIT_PYTHON_DIR="${CMAKE_BINARY_DIR}/python")

# The Python module rinskit._core and the pure-Python package (plots, report, Dask) beside it,
# in BUILD/python/rinskit: importable from the build tree with PYTHONPATH=BUILD/python.
# A sanitized module cannot load into Debian's (unsanitized) interpreter: sanitizer builds leave
# it out, and the pure-Python package (report, plots) still works without it.
if(RINSKIT_SANITIZE)
  set(RINSKIT_BUILD_PYTHON_DEFAULT OFF)
else()
  set(RINSKIT_BUILD_PYTHON_DEFAULT ON)
endif()
option(RINSKIT_BUILD_PYTHON "Build the Python module (needs pybind11 and Python 3 headers)" ${RINSKIT_BUILD_PYTHON_DEFAULT})
if(RINSKIT_BUILD_PYTHON)
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG)
  if(NOT pybind11_FOUND OR NOT Python3_Development.Module_FOUND)
    message(WARNING "pybind11 or the Python headers were not found: the Python module is not built")
    set(RINSKIT_BUILD_PYTHON OFF)
  endif()
endif()
set(RINSKIT_PYTHON_OUT ${CMAKE_BINARY_DIR}/python/rinskit)
set(RINSKIT_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where `cmake --install` puts the rinskit Python package (relative to the prefix)")
# An installed `rinskit` finds the package installed beside it (<prefix>/<this>), else the build tree's.
target_compile_definitions(rinskit_cli PRIVATE RINSKIT_PYTHON_INSTALL_DIR="${RINSKIT_PYTHON_INSTALL_DIR}")
if(RINSKIT_BUILD_PYTHON)
  pybind11_add_module(rinskit_python python/src/module.cpp)
  set_target_properties(rinskit_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${RINSKIT_PYTHON_OUT})
  target_link_libraries(rinskit_python PRIVATE rinskit_pipeline)
  rinskit_warnings(rinskit_python)
  install(TARGETS rinskit_python LIBRARY DESTINATION ${RINSKIT_PYTHON_INSTALL_DIR}/rinskit)
endif()
# The pure-Python package (the report, plots, Dask runner) is copied beside it in every build.
if(Python3_Interpreter_FOUND)
  file(GLOB RINSKIT_PY_FILES CONFIGURE_DEPENDS python/rinskit/*.py python/rinskit/*.pyi python/rinskit/py.typed)
  set(RINSKIT_PY_COPIES "")
  foreach(f ${RINSKIT_PY_FILES})
    get_filename_component(n ${f} NAME)
    add_custom_command(OUTPUT ${RINSKIT_PYTHON_OUT}/${n} COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${RINSKIT_PYTHON_OUT}/${n}
                       DEPENDS ${f})
    list(APPEND RINSKIT_PY_COPIES ${RINSKIT_PYTHON_OUT}/${n})
  endforeach()
  add_custom_target(rinskit_python_package ALL DEPENDS ${RINSKIT_PY_COPIES})
  add_dependencies(rinskit_cli rinskit_python_package)
  install(FILES ${RINSKIT_PY_FILES} DESTINATION ${RINSKIT_PYTHON_INSTALL_DIR}/rinskit)
endif()
install(TARGETS rinskit_cli RUNTIME DESTINATION bin)

# Examples: a C++ program that defines a new scheme, analyses, simulates and navigates it
# (examples/python/new_scheme.py does the same from Python).
add_executable(example_new_scheme examples/cpp/new_scheme.cpp)
target_link_libraries(example_new_scheme PRIVATE rinskit_pipeline)
rinskit_warnings(example_new_scheme)

if(RINSKIT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(RINSKIT_BUILD_TESTS OR RINSKIT_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
if(RINSKIT_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
