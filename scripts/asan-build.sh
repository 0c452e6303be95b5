#!/usr/bin/env bash
# The sanitizers' build tree, build-asan/, shared by scripts/sanitize.sh (the whole suite under
# the sanitizers) and scripts/fuzz.sh (the libFuzzer targets): one clang 14 Debug build with
# AddressSanitizer + UndefinedBehaviorSanitizer and the fuzz targets, so the libraries and their
# Eigen-heavy sources compile once for both (docs/robustness.md, "CI time").
#   scripts/asan-build.sh [TARGET...]     default: everything (the suite and the fuzz targets)
# clang's -fsanitize=undefined at -O1 has every check of GCC's (float-cast-overflow included,
# which GCC leaves out) and `function` besides. libFuzzer's coverage (-fsanitize=fuzzer-no-link,
# RINSKIT_BUILD_FUZZ) is on the readers' libraries (rinskit_io, rinskit_pipeline) and the fuzz
# targets only: on every target it made the sanitized tests run about twice as long.
# Debug information is line tables only (-gline-tables-only): every sanitizer report keeps its
# file:line stack, and the build is cheaper than with -g's full information.
set -euo pipefail
cd "$(dirname "$0")/.."
export CCACHE_BASEDIR="$PWD"
# A Debug build carries debug information, and ccache hashes the build folder into it by default;
# CMakeLists.txt maps the folder away there, so it need not, and a clone in another folder hits.
export CCACHE_NOHASHDIR=1
# A tree that an older scripts/sanitize.sh configured with GCC: configure it again for clang.
if [ -f build-asan/CMakeCache.txt ] && ! grep -q '^CMAKE_CXX_COMPILER:[A-Z]*=.*clang++-14$' build-asan/CMakeCache.txt; then
  rm -rf build-asan/CMakeCache.txt build-asan/CMakeFiles
fi
# No Python module: a sanitized extension cannot load into Debian's unsanitized interpreter (the
# Release build of scripts/test.sh runs the Python tests). No benchmarks.
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_COMPILER=clang++-14 \
  -DCMAKE_CXX_FLAGS_DEBUG=-gline-tables-only -DRINSKIT_SANITIZE=address,undefined -DRINSKIT_BUILD_FUZZ=ON \
  -DRINSKIT_BUILD_TESTS=ON -DRINSKIT_BUILD_BENCH=OFF -DRINSKIT_BUILD_PYTHON=OFF >/dev/null
if [ $# -gt 0 ]; then
  cmake --build build-asan -j"$(nproc)" --target "$@"
else
  cmake --build build-asan -j"$(nproc)"
fi
