#!/usr/bin/env bash
# Builds every libFuzzer target (fuzz/targets.h) with clang, AddressSanitizer and UBSan, and runs
# each for a bounded time on a scratch copy of its seed corpus, so the committed corpora are never
# changed. Fails when a target crashes, leaks, trips a sanitizer or times out on one input; the
# reproducer is left in the work folder and named in the output.
#
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]
#
# SECONDS_PER_TARGET defaults to 10; with TARGET names only those run. Needs clang and
# libclang-rt-dev (scripts/setup.sh installs both). Builds in build/fuzz (DIORAMA_FUZZ_BUILD to
# override) and works in a temporary folder it prints, removed when every target passed.
set -euo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"
seconds="${1:-10}"
[ $# -gt 0 ] && shift
if ! [[ "$seconds" =~ ^[0-9]+$ ]] || [ "$seconds" -eq 0 ]; then
  echo "fuzz.sh: seconds per target must be a positive whole number, got '$seconds'" >&2
  exit 2
fi
build="${DIORAMA_FUZZ_BUILD:-$root/build/fuzz}"
for tool in clang clang++ cmake ninja; do
  command -v "$tool" >/dev/null || { echo "fuzz.sh: $tool is not installed (run scripts/setup.sh)" >&2; exit 2; }
done

cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DDIORAMA_FUZZ=ON -DDIORAMA_SANITIZE=ON -DDIORAMA_BUILD_TESTS=OFF >/dev/null
cmake --build "$build" --target fuzz

# The target list, as fuzz/CMakeLists.txt reads it.
mapfile -t all < <(grep -oE 'X\(fuzz_[a-z0-9_]+\)' "$root/fuzz/targets.h" | sed -E 's/X\((.*)\)/\1/')
if [ $# -gt 0 ]; then targets=("$@"); else targets=("${all[@]}"); fi

work="$(mktemp -d "${TMPDIR:-/tmp}/diorama-fuzz.XXXXXX")"
echo "fuzz.sh: ${#targets[@]} targets, ${seconds} s each, work folder $work"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
failed=()
for t in "${targets[@]}"; do
  bin="$build/fuzz/$t"
  seeds="$root/fuzz/corpus/$t"
  [ -x "$bin" ] || { echo "fuzz.sh: no binary for $t" >&2; failed+=("$t"); continue; }
  [ -d "$seeds" ] || { echo "fuzz.sh: no corpus for $t" >&2; failed+=("$t"); continue; }
  mkdir -p "$work/$t/corpus" "$work/$t/artifacts"
  cp -R "$seeds/." "$work/$t/corpus/"
  # -timeout: one input over 10 s is a hang; -rss_limit_mb: a runaway allocation is a failure.
  if "$bin" "$work/$t/corpus" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
       -artifact_prefix="$work/$t/artifacts/" -print_final_stats=1 >"$work/$t/log" 2>&1; then
    runs="$(grep -oE 'stat::number_of_executed_units: *[0-9]+' "$work/$t/log" | grep -oE '[0-9]+$' || echo '?')"
    printf '  %-32s ok, %s executions\n' "$t" "$runs"
  else
    printf '  %-32s FAILED (log %s)\n' "$t" "$work/$t/log"
    ls "$work/$t/artifacts" 2>/dev/null | sed "s|^|    reproducer: $work/$t/artifacts/|"
    failed+=("$t")
  fi
done

if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz.sh: ${#failed[@]} target(s) failed: ${failed[*]}; logs and reproducers in $work" >&2
  exit 1
fi
rm -rf "$work"
echo "fuzz.sh: every target ran ${seconds} s without a finding"
