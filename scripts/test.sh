#!/usr/bin/env bash
# Install, build, and run the whole default test suite (what CI runs), then the checks of
# docs/robustness.md: the suite again under AddressSanitizer and UndefinedBehaviorSanitizer
# (scripts/sanitize.sh, build-asan/) and every fuzz target for a short fixed time
# (scripts/fuzz.sh, build-fuzz/).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
export CCACHE_BASEDIR="$PWD"  # cache hits across clones of the same sources
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 600
bash scripts/sanitize.sh
bash scripts/fuzz.sh "${RINSKIT_FUZZ_SECONDS:-30}"
