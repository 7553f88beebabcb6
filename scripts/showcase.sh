#!/usr/bin/env bash
# The main job: sets everything up, builds, and compiles the example scenes into packs under
# out/, printing what each pack holds.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc 2>/dev/null || echo 2)"
mkdir -p out
for scene in showcase orbit; do
  build/release/compiler/diorama-compile "scenes/$scene.yaml" -o "out/$scene.pack"
done
build/release/compiler/diorama-compile --info out/showcase.pack
