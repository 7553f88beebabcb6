#!/usr/bin/env bash
# The cost of shadow maps: diorama-play's steady time per frame on the gallery at 1280x720
# headless with its key light's shadow map and without it, in one run on this machine.
# Usage: bench/shadow_bench.sh BUILD_DIR [FRAMES]
# The two packs differ only in the key light's `shadow:` line (added when the scene has none,
# removed when it has one; the copies live in scenes/ for the scene's relative paths and are
# deleted on exit). Each runs FRAMES frames (default 30) three times, interleaved so a change of
# load hits both; each figure is the best of the three (draw + read back, PNG writing excluded).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:?usage: bench/shadow_bench.sh BUILD_DIR [FRAMES]}
frames=${2:-30}
compile="$build/compiler/diorama-compile"
play="$build/player/diorama-play"
for exe in "$compile" "$play"; do
  [ -x "$exe" ] || { echo "build $exe first (cmake --build $build)" >&2; exit 2; }
done
work=$(mktemp -d)
with=scenes/.shadow_bench_with_$$.yaml
without=scenes/.shadow_bench_without_$$.yaml
trap 'rm -rf "$work" "$with" "$without"' EXIT
LP_NUM_THREADS=$(nproc)
export LP_NUM_THREADS

# The key light is the scene's first light: its `intensity:` line is followed by the shadow.
grep -v '^    shadow:' scenes/gallery.yaml >"$without"
sed 's/^\(    intensity: 1.0\)$/\1\n    shadow: true/' "$without" >"$with"
grep -q '^    shadow: true' "$with" || { echo "could not give the gallery's key light a shadow" >&2; exit 1; }
"$compile" "$with" -o "$work/with.pack" -q
"$compile" "$without" -o "$work/without.pack" -q

before() { sed -n "s/.* \([0-9.]*\) ms $2.*/\1/p" "$1" | head -1; }
min() { python3 -c "import sys; print('%.2f' % min(float(x) for x in sys.argv[1:]))" "$@"; }
echo "load before: $(uptime | sed 's/.*load average: //'); LP_NUM_THREADS=$LP_NUM_THREADS; $frames frames"
w=() o=()
for _ in 1 2 3; do
  for kind in with without; do
    rm -rf "$work/seq" && mkdir "$work/seq"
    "$play" "$work/$kind.pack" --size 1280x720 --frames "0:$((frames - 1))" -o "$work/seq/f_%04d.png" \
      --verbose 2>"$work/$kind.log"
    t=$(before "$work/$kind.log" "per frame to render")
    if [ "$kind" = with ]; then w+=("$t"); else o+=("$t"); fi
  done
done
echo "load after: $(uptime | sed 's/.*load average: //')"
bw=$(min "${w[@]}") bo=$(min "${o[@]}")
printf '%-28s %14s\n' "gallery" "per frame(ms)"
printf '%-28s %14s\n' "key light with a shadow map" "$bw"
printf '%-28s %14s\n' "without" "$bo"
printf '%-28s %14s\n' "ratio with/without" "$(python3 -c "print('%.2f' % ($bw / $bo))")"
echo "runs: with ${w[*]}; without ${o[*]}"
