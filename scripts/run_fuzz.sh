#!/usr/bin/env bash
# Runs the libFuzzer targets built in BUILD_DIR (cmake -DRISKPLAN_FUZZ=ON, see
# docs/robustness.md) for SECONDS each, or for N inputs each from a fixed random seed
# (runs=N: the same inputs on every machine, so CI passes or fails the same way), seeded with
# the shipped files and the bad-input corpus. Any crash, sanitizer report, leak, timeout,
# out-of-memory or a fuzzer that does not stop fails (exit 1); the reproducer is left in
# BUILD_DIR/fuzz-findings/.
# usage: scripts/run_fuzz.sh [BUILD_DIR=build-fuzz] [SECONDS=60 | runs=N]
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build-fuzz}"
budget="${2:-60}"
case "$budget" in
  runs=*) total=300; limit=(-runs="${budget#runs=}" -seed=1 -max_total_time=$total)
          what="${budget#runs=} inputs" ;;
  *) total="$budget"; limit=(-max_total_time="$budget"); what="$budget s" ;;
esac
# libFuzzer checks its time budget only between inputs and relies on a SIGALRM handler for
# -timeout; once (yaml-cpp's endless LoadAll, now avoided) neither ended a CI run within its 90
# minutes. So each target also runs under coreutils timeout, which ends a stuck fuzzer (and
# fails the run) a minute past its budget.
watchdog=(timeout --kill-after=10 $((total + 60)))
seeds="$build/fuzz-seeds"
findings="$build/fuzz-findings"
mkdir -p "$seeds/map" "$findings"

# Map seeds: the first byte says whether the rest is an image (0) or a map YAML (1).
for f in data/maps/* tests/data/scenarios_bad/maps/*; do
  case "$f" in
    *.py) continue ;;
    *.yaml) marker='\001' ;;
    *) marker='\000' ;;
  esac
  { printf "$marker"; cat "$f"; } > "$seeds/map/$(basename "$f")"
done

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
status=0
run() {  # target, seed directories...
  local target=$1; shift
  local corpus="$build/fuzz-corpus/$target"
  mkdir -p "$corpus"
  echo "run_fuzz: $target for $what"
  if ! "${watchdog[@]}" "$build/fuzz/$target" "${limit[@]}" -rss_limit_mb=2048 -timeout=20 \
      -print_final_stats=1 -artifact_prefix="$findings/$target-" "$corpus" "$@" \
      > "$build/fuzz-$target.log" 2>&1; then
    echo "run_fuzz: $target FOUND A PROBLEM; log $build/fuzz-$target.log, inputs in $findings/"
    tail -n 40 "$build/fuzz-$target.log"
    status=1
  fi
}
run fuzz_scenario data/scenarios tests/data/scenarios_good tests/data/scenarios_bad \
  tests/data/scenarios_slow
run fuzz_campaign data/campaigns
run fuzz_map "$seeds/map"
exit $status
