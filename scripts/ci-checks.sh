#!/usr/bin/env bash
# What CI runs after the README's test command (docs/robustness.md): the suite again under
# AddressSanitizer and UndefinedBehaviorSanitizer (scripts/sanitize.sh), every fuzz target for a
# short fixed time (scripts/fuzz.sh), both in the one clang tree build-asan/ (scripts/asan-build.sh:
# the fuzz step finds everything built), and `pip install .` of the sources into a fresh venv,
# then a short calibration from another folder (scripts/pip-check.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/sanitize.sh
bash scripts/fuzz.sh "${RINSKIT_FUZZ_SECONDS:-30}"
bash scripts/pip-check.sh
