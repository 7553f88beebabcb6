#!/usr/bin/env bash
# The main job: sets everything up, builds, compiles the example scenes into packs and renders
# them headless into out/: the showcase as a picture, five frames and a short video of orbit,
# four frames and a video of the posed characters, and the shading gallery, plain and labelled.
# When a display is available it then opens the showcase in a window (ESC closes it).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc 2>/dev/null || echo 2)"
bin=build/release
mkdir -p out/orbit out/characters
for scene in showcase orbit characters gallery; do
  "$bin/compiler/diorama-compile" "scenes/$scene.yaml" -o "out/$scene.pack"
done
"$bin/compiler/diorama-compile" --info out/showcase.pack

play="$bin/player/diorama-play"
"$play" out/showcase.pack --size 1280x720 --msaa 4 -o out/showcase.png --verbose
# orbit lasts 12 s at 30 fps: five frames spread over it, and the whole scene as a video.
"$play" out/orbit.pack --size 1280x720 --msaa 4 --frames 0:288:72 -o 'out/orbit/frame_%04d.png'
"$play" out/orbit.pack --size 1280x720 --msaa 4 --video out/orbit.mp4
# characters lasts 8 s at 30 fps: four frames spread over it, and the whole scene as a video.
"$play" out/characters.pack --size 1280x720 --msaa 4 --frames 0:180:60 -o 'out/characters/frame_%04d.png'
"$play" out/characters.pack --size 1280x720 --msaa 4 --video out/characters.mp4
# gallery: every shading model on one sphere each; the labelled copy is docs/images/gallery.png's recipe.
"$play" out/gallery.pack --size 1280x720 --msaa 4 -o out/gallery.png
scripts/gallery-picture.sh "$bin" out/gallery_labelled.png
echo "wrote out/showcase.png, out/orbit/frame_0000.png .. frame_0288.png, out/orbit.mp4,"
echo "      out/characters/frame_0000.png .. frame_0180.png, out/characters.mp4,"
echo "      out/gallery.png and out/gallery_labelled.png"

if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]; then
  echo "opening the showcase in a window (ESC closes it)"
  "$play" out/showcase.pack --size 1280x720 --msaa 4
else
  echo "no display: skipping the window (run $play out/showcase.pack on a desktop)"
fi
