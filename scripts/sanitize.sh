#!/usr/bin/env bash
# The whole test suite in a Debug build with AddressSanitizer and UndefinedBehaviorSanitizer
# (plus float-cast-overflow, which GCC leaves out of "undefined"), in build-asan/. Any report
# fails the test it happens in. Part of scripts/test.sh (what CI runs).
set -euo pipefail
cd "$(dirname "$0")/.."
export CCACHE_BASEDIR="$PWD"
# A Debug build carries debug information, and ccache hashes the build folder into it by default;
# CMakeLists.txt maps the folder away there, so it need not, and a clone in another folder hits.
export CCACHE_NOHASHDIR=1
# No Python module: a sanitized extension cannot load into Debian's unsanitized interpreter (the
# Release build of step 1 runs the Python tests).
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DRINSKIT_SANITIZE=address,undefined,float-cast-overflow \
  -DRINSKIT_BUILD_BENCH=OFF -DRINSKIT_BUILD_PYTHON=OFF >/dev/null
cmake --build build-asan -j"$(nproc)"
export ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir build-asan --output-on-failure -j"$(nproc)" --timeout 1800
