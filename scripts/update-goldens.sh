#!/usr/bin/env bash
# Regenerates the golden frames in tests/golden/ from the current player, on purpose: renders
# each entry of tests/golden/goldens.json exactly as tests/golden_test.cpp does (diorama-play's
# default headless backend, MSAA off, LP_NUM_THREADS=2) and compares it with the current golden
# under the golden's tolerance. It replaces the goldens the test would fail, and prints for
# each the diff report and where the old image, the new one and a heat map are, so you look at
# them before committing; say in the commit message why they differ. Goldens that differ only
# within the tolerance (another processor's rounding, see goldens.json) are reported and kept,
# so running this on another machine does not churn them. The golden test never writes one.
#   scripts/update-goldens.sh          build the release preset, then update
#   scripts/update-goldens.sh --all    also replace goldens that differ within the tolerance
#   scripts/update-goldens.sh --check  render and report, change nothing (exit 1 when the test
#                                      would fail)
# DIORAMA_BUILD_DIR=build/x uses that (configured) build folder instead of the release preset.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

check_only=0
replace_all=0
case "${1:-}" in
  "") ;;
  --check) check_only=1 ;;
  --all) replace_all=1 ;;
  *) echo "usage: scripts/update-goldens.sh [--all | --check]" >&2; exit 2 ;;
esac

bin=${DIORAMA_BUILD_DIR:-build/release}
if [ -z "${DIORAMA_BUILD_DIR:-}" ]; then
  scripts/setup.sh
  cmake --preset release >/dev/null
fi
cmake --build "$bin" -j "$(nproc 2>/dev/null || echo 2)" --target diorama-compile diorama-play diorama-diff
compile=$bin/compiler/diorama-compile
play=$bin/player/diorama-play
diff=$bin/diff/diorama-diff

# Old goldens, new frames and heat maps stay here to be looked at.
work=$bin/golden-update
rm -rf "$work"
mkdir -p "$work/old" "$work/new" "$work/diff" "$work/packs"

# One line per golden: image, scene, "time T" or "frame F", and its tolerance (max channel
# delta, max failing fraction, max mean channel delta); the size once.
size=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["size"])' tests/golden/goldens.json)
entries=$(python3 - tests/golden/goldens.json <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
for g in j["goldens"]:
    when = ("time", g["time"]) if "time" in g else ("frame", g["frame"])
    t = g.get("tolerance", j["tolerance"])
    print(g["image"], g["scene"], when[0], when[1],
          t["max_channel_delta"], t["max_failing_fraction"], t["max_mean_channel_delta"])
PY
)

export LP_NUM_THREADS=2 MESA_SHADER_CACHE_DISABLE=true
renderer=""
changed=()
within=()
while read -r image scene kind value delta fraction mean; do
  pack="$work/packs/$(basename "${scene%.*}").pack"
  [ -f "$pack" ] || "$compile" "$scene" -o "$pack" -q
  new="$work/new/$image"
  if [ "$kind" = time ]; then
    log=$("$play" "$pack" --size "$size" --verbose --time "$value" -o "$new" 2>&1)
  else
    printf -v numbered 'frame_%04d.png' "$value"
    log=$("$play" "$pack" --size "$size" --verbose --frames "$value:$value" -o "$work/new/frame_%04d.png" 2>&1)
    mv "$work/new/$numbered" "$new"
  fi
  renderer=$(printf '%s\n' "$log" | sed -n 's/.*GL renderer //p' | head -n 1)
  old="tests/golden/$image"
  if [ ! -f "$old" ]; then
    changed+=("$image")
    echo "NEW: $image (no golden before): $root/$new"
    continue
  fi
  if "$diff" "$old" "$new" >/dev/null 2>&1; then
    echo "unchanged: $image"
    continue
  fi
  # The golden test's verdict: diorama-diff's per-pixel tolerance, then the mean's cap.
  verdict=$("$diff" "$old" "$new" --json --max-channel-delta "$delta" --max-failing-fraction "$fraction" |
            python3 -c 'import json,sys; r=json.load(sys.stdin); m=float(sys.argv[1]);
print("fails" if not r["match"] or r["mean_channel_delta"] > m else "within")' "$mean" || true)
  cp "$old" "$work/old/$image"
  heat="$work/diff/${image%.png}.diff.png"
  if [ "$verdict" = within ] && [ $replace_all -eq 0 ]; then
    within+=("$image")
    echo "within tolerance, kept: $image (--all replaces it)"
  else
    changed+=("$image")
    echo "CHANGED: $image"
  fi
  "$diff" "$old" "$new" --max-channel-delta "$delta" --max-failing-fraction "$fraction" --diff "$heat" |
    sed 's/^/    /' || true
  echo "    old:      $root/$work/old/$image"
  echo "    new:      $root/$new"
  echo "    heat map: $root/$heat"
done <<< "$entries"

echo "renderer: $renderer"
if [ ${#changed[@]} -eq 0 ]; then
  echo "no golden needs updating (${#within[@]} differ within the tolerance)"
  exit 0
fi
if [ $check_only -eq 1 ]; then
  echo "${#changed[@]} golden(s) would fail the golden test: ${changed[*]} (--check: nothing written)"
  exit 1
fi
for image in "${changed[@]}"; do cp "$work/new/$image" "tests/golden/$image"; done
# What made them: the renderer string (the golden test prints it beside its own on failure)
# and the processor, since llvmpipe's code depends on it.
cpu=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo 2>/dev/null | head -n 1)
{
  echo "$renderer"
  echo "processor: ${cpu:-unknown}; GALLIUM_OVERRIDE_CPU_CAPS=${GALLIUM_OVERRIDE_CPU_CAPS:-unset}"
} > tests/golden/RENDERER.txt
echo "updated ${#changed[@]} golden(s): ${changed[*]}"
echo "look at the old and new images above before committing; git status:"
git status --short tests/golden/
