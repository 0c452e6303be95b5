#!/usr/bin/env bash
# The whole test suite under AddressSanitizer and UndefinedBehaviorSanitizer, in the sanitizers'
# tree build-asan/ (scripts/asan-build.sh: clang 14, Debug, -O1, shared with scripts/fuzz.sh).
# Any report fails the test it happens in. Part of scripts/ci-checks.sh (what CI runs).
# RINSKIT_SANITIZED=1 gives the few longest tests their shortened case (the same assertions on a
# shorter input; docs/robustness.md, "CI time"); the Release suite of scripts/test.sh runs them whole.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/asan-build.sh
export ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export RINSKIT_SANITIZED=1
ctest --test-dir build-asan --output-on-failure -j"$(nproc)" --timeout 1800
