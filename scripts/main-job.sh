#!/usr/bin/env bash
# Install, build, and run the main job on its built-in defaults.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
export CCACHE_BASEDIR="$PWD"  # cache hits across clones of the same sources
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
./build/rinskit paper "$@"
