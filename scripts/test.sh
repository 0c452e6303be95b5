#!/usr/bin/env bash
# The README's test command: install what is missing, build (Release), and run the whole test
# suite (C++ and Python). The sanitizer and fuzz runs CI adds are scripts/ci-checks.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
export CCACHE_BASEDIR="$PWD"  # cache hits across clones of the same sources
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 600
