#!/usr/bin/env bash
# Sets everything up and runs every test: a release build with warnings as errors, then the
# same suite under AddressSanitizer and UndefinedBehaviorSanitizer. After the release suite, the
# golden and pixel tests run once more with llvmpipe generating code for another processor
# (GALLIUM_OVERRIDE_CPU_CAPS), so a golden tolerance that only holds on one machine fails here.
# Last, every libFuzzer target runs for a few seconds under ASan+UBSan (scripts/fuzz.sh), from
# its committed seeds: DIORAMA_FUZZ_SECONDS per target, 5 by default.
#   scripts/test.sh           all three (release, asan, fuzz)
#   scripts/test.sh release   one of them (release, debug, asan or fuzz)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh

configs=("$@")
[ ${#configs[@]} -gt 0 ] || configs=(release asan fuzz)
jobs=$(nproc 2>/dev/null || echo 2)

for preset in "${configs[@]}"; do
  if [ "$preset" = fuzz ]; then
    echo "== fuzz: every libFuzzer target under ASan+UBSan, ${DIORAMA_FUZZ_SECONDS:-5} s each"
    scripts/fuzz.sh "${DIORAMA_FUZZ_SECONDS:-5}"
    continue
  fi
  echo "== $preset: configure and build"
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$jobs"
  echo "== $preset: test"
  ctest --preset "$preset" -j "$jobs"
  if [ "$preset" = release ]; then
    # nosse: of the feature sets Mesa 22.3 accepts, the one whose frames differ most from an
    # AVX2/FMA machine's (2.3% of the showcase's pixels by 1; sse4.1 moves 0.02%). ctest passes
    # the environment on to the tests and they to the player. The goldens, the per-model shading
    # checks, and the exact EGL-against-OSMesa and same-frame-twice checks.
    echo "== $preset: golden and pixel tests again, llvmpipe as on a processor without SSE"
    GALLIUM_OVERRIDE_CPU_CAPS=nosse ctest --preset "$preset" -j "$jobs" -L gl --no-tests=error \
      -R '^(Goldens/GoldenFrame\.|Shading\.|PlayerRender\.(EglAndOsmesaGiveIdenticalPixels|SameFrameTwiceGivesSameBytes)$)'
  fi
done
