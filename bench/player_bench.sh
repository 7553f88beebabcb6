#!/usr/bin/env bash
# Start-up and frame times of diorama-play against raw-gl-floor (bench/raw_gl_floor.cpp: the
# same triangles, shaders and uniforms with the least GL work), on a scene (the showcase
# unless SCENE says) at 1280x720 headless, in one run on this machine.
# Usage: bench/player_bench.sh BUILD_DIR [FRAMES [SCENE]], e.g. build/release 30 scenes/gallery.yaml
# Each program runs FRAMES frames (default 300: frames 0:299) three times, interleaved so a
# change of load hits both; each figure is the best of the three. Prints the time from start
# to the first frame's pixels, the steady time per frame (draw + read back, frames 2..N, PNG
# writing excluded), the ratios player/floor, and the wall time of a whole process drawing and
# writing one frame (the floor's only draws it). A diagnostic row says whether uniforms cost
# anything: the floor setting them the way the player does (looked up by name at every use).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:?usage: bench/player_bench.sh BUILD_DIR [FRAMES [SCENE]]}
frames=${2:-300}
scene=${3:-scenes/showcase.yaml}
compile="$build/compiler/diorama-compile"
play="$build/player/diorama-play"
floor="$build/bench/raw-gl-floor"
diff="$build/diff/diorama-diff"
for exe in "$compile" "$play" "$floor" "$diff"; do
  [ -x "$exe" ] || { echo "build $exe first (cmake --build $build)" >&2; exit 2; }
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# llvmpipe's rasteriser threads: every core, the same for both programs.
LP_NUM_THREADS=$(nproc)
export LP_NUM_THREADS
# raw-gl-floor draws no shadow maps: a scene with them is measured without them (its lights'
# `shadow:` lines left out of a copy beside it, for its relative paths); bench/shadow_bench.sh
# times what they cost.
if grep -q '^    shadow:' "$scene"; then
  copy="$(dirname "$scene")/.player_bench_$$.yaml"
  trap 'rm -rf "$work" "$copy"' EXIT
  grep -v '^    shadow:' "$scene" >"$copy"
  echo "raw-gl-floor draws no shadow maps: both programs draw $scene without its lights' shadow maps"
  scene=$copy
fi
"$compile" "$scene" -o "$work/showcase.pack" -q

min() { python3 -c "import sys; print('%.2f' % min(float(x) for x in sys.argv[1:]))" "$@"; }
ratio() { python3 -c "import sys; print('%.2f' % (float(sys.argv[1]) / float(sys.argv[2])))" "$1" "$2"; }
# In the log file $1: the number of milliseconds after the text $2, or before the text $2.
after() { sed -n "s/.*$2 \([0-9.]*\) ms.*/\1/p" "$1" | head -1; }
before() { sed -n "s/.* \([0-9.]*\) ms $2.*/\1/p" "$1" | head -1; }

# The two programs must draw the same image, or the comparison means nothing.
"$play" "$work/showcase.pack" --size 1280x720 --time 0 -o "$work/play0.png" 2>/dev/null
"$floor" "$work/showcase.pack" --frames 1 --png "$work/floor0.png" >/dev/null
if ! "$diff" "$work/play0.png" "$work/floor0.png" >"$work/diff.txt"; then
  echo "raw-gl-floor's frame 0 differs from diorama-play's:" >&2
  cat "$work/diff.txt" >&2
  exit 1
fi

echo "scene: $scene"
echo "load before: $(uptime | sed 's/.*load average: //'); LP_NUM_THREADS=$LP_NUM_THREADS; $frames frames"
p_first=() p_frame=() f_first=() f_frame=() f_median=() u_first=() u_frame=()
for _ in 1 2 3; do
  rm -rf "$work/seq" && mkdir "$work/seq"
  "$play" "$work/showcase.pack" --size 1280x720 --frames "0:$((frames - 1))" -o "$work/seq/f_%04d.png" \
    --verbose 2>"$work/play.log"
  p_first+=("$(after "$work/play.log" "first frame after")")
  p_frame+=("$(before "$work/play.log" "per frame to render")")
  "$floor" "$work/showcase.pack" --frames "$frames" >"$work/floor.log"
  f_first+=("$(after "$work/floor.log" "first frame after")")
  f_frame+=("$(after "$work/floor.log" "mean")")
  f_median+=("$(after "$work/floor.log" "median")")
  "$floor" "$work/showcase.pack" --frames "$frames" --player-uniforms >"$work/floor_u.log"
  u_first+=("$(after "$work/floor_u.log" "first frame after")")
  u_frame+=("$(after "$work/floor_u.log" "mean")")
done
rm -rf "$work/seq"

best_wall() {  # prints the best wall time in ms of running "$@" three times
  local best=""
  for _ in 1 2 3; do
    local t0 t1
    t0=$(date +%s.%N); "$@" >/dev/null 2>&1; t1=$(date +%s.%N)
    best=$(python3 -c "a='$best'; d=($t1-$t0)*1000; print('%.1f' % (d if a=='' else min(float(a), d)))")
  done
  echo "$best"
}
p_wall=$(best_wall "$play" "$work/showcase.pack" --size 1280x720 --time 0 -o "$work/one.png")
# The floor writes its PNG with stb, far slower than the player's libpng: time it drawing only,
# so its row is a floor for the player's (which includes writing the PNG) in this column too.
f_wall=$(best_wall "$floor" "$work/showcase.pack" --frames 1)
echo "load after: $(uptime | sed 's/.*load average: //')"

pf=$(min "${p_first[@]}") pt=$(min "${p_frame[@]}")
ff=$(min "${f_first[@]}") ft=$(min "${f_frame[@]}") fm=$(min "${f_median[@]}")
uf=$(min "${u_first[@]}") ut=$(min "${u_frame[@]}")
printf '%-34s %16s %16s %18s\n' program "first frame(ms)" "per frame(ms)" "1-frame wall(ms)"
printf '%-34s %16s %16s %18s\n' diorama-play "$pf" "$pt" "$p_wall"
printf '%-34s %16s %16s %18s\n' raw-gl-floor "$ff" "$ft" "$f_wall"
printf '%-34s %16s %16s %18s\n' "ratio player/floor" "$(ratio "$pf" "$ff")" "$(ratio "$pt" "$ft")" \
  "$(ratio "$p_wall" "$f_wall")"
echo "diagnostics:"
printf '%-34s %16s %16s %18s\n' "raw-gl-floor --player-uniforms" "$uf" "$ut" -
echo "per frame: mean over frames 2..$frames (draw + glReadPixels); floor median $fm ms; best of 3 runs"
echo "runs: player first ${p_first[*]}, per frame ${p_frame[*]}; floor first ${f_first[*]}, per frame ${f_frame[*]}"
