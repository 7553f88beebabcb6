#!/usr/bin/env bash
# Sets everything up and runs every test: a release build with warnings as errors, then the
# same suite under AddressSanitizer and UndefinedBehaviorSanitizer.
#   scripts/test.sh           both configurations
#   scripts/test.sh release   one of them (release, debug or asan)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh

configs=("$@")
[ ${#configs[@]} -gt 0 ] || configs=(release asan)
jobs=$(nproc 2>/dev/null || echo 2)

for preset in "${configs[@]}"; do
  echo "== $preset: configure and build"
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$jobs"
  echo "== $preset: test"
  ctest --preset "$preset" -j "$jobs"
done
