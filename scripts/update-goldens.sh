#!/usr/bin/env bash
# Regenerates the golden frames in tests/golden/ from the current player, on purpose. Look at
# the old and new images before committing (git diff shows which changed; open both) and say in
# the commit message why they differ.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc 2>/dev/null || echo 2)"
DIORAMA_UPDATE_GOLDENS=1 ctest --preset release -R '^Goldens/' --output-on-failure
git status --short tests/golden/
