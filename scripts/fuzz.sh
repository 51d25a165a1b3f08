#!/usr/bin/env bash
# Builds the libFuzzer targets of every mesh loader (clang, ASan + UBSan) and runs each for a bounded time, seeded with
# tests/data/malformed (the refused corpus) and tests/fuzz/seeds (small valid files). Fails on any finding: a crash,
# a sanitizer report, an exception other than IoError/GeometryError, a timeout or an out-of-memory.
#
#   FUZZ_SECONDS=20   seconds per target          FUZZ_TARGETS="stl obj ply off gltf glb volume"   which ones
#   FUZZ_BUILD=build-fuzz   build folder           FUZZ_JOBS=2   build parallelism
# Findings are kept in $FUZZ_BUILD/fuzz-findings/<target>/; the grown corpus in $FUZZ_BUILD/fuzz-corpus/<target>/.
# Reproduce one with: $FUZZ_BUILD/bin/<target>_fuzz FILE
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${FUZZ_BUILD:-$root/build-fuzz}
seconds=${FUZZ_SECONDS:-20}
default_targets="stl obj ply off gltf glb"
[[ -f $root/tests/fuzz/volume_fuzz.cpp ]] && default_targets+=" volume"  # the CT volume readers, when present
targets=${FUZZ_TARGETS:-$default_targets}
jobs=${FUZZ_JOBS:-2}

command -v clang++ >/dev/null || { echo "fuzz.sh: needs clang (apt-get install clang)" >&2; exit 2; }

mkdir -p "$build"
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DSKULLCUT_FUZZ=ON -DSKULLCUT_BUILD_TESTS=OFF \
  -DSKULLCUT_BUILD_BENCHMARKS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo >"$build/configure.log" 2>&1 ||
  { cat "$build/configure.log" >&2; echo "fuzz.sh: configure failed" >&2; exit 2; }
fuzzers=()
for t in $targets; do fuzzers+=("${t}_fuzz"); done
ninja -C "$build" -j"$jobs" "${fuzzers[@]}"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:allocator_may_return_null=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

failed=()
for t in $targets; do
  corpus=$build/fuzz-corpus/$t
  findings=$build/fuzz-findings/$t
  seeds=$build/fuzz-seeds/$t
  rm -rf "$seeds"
  mkdir -p "$corpus" "$findings" "$seeds"
  # Every target starts from valid files of its format: without them the fuzzer sees only refusals.
  if ! compgen -G "$root/tests/fuzz/seeds/$t/*" >/dev/null; then
    echo "fuzz.sh: no valid seeds in tests/fuzz/seeds/$t" >&2
    exit 2
  fi
  cp "$root"/tests/fuzz/seeds/"$t"/* "$seeds"/
  cp "$root"/tests/data/malformed/*."$t" "$seeds"/ 2>/dev/null || true
  [[ $t == volume ]] && { cp "$root"/tests/data/malformed_volumes/* "$seeds"/ 2>/dev/null || true; }
  log=$build/fuzz-$t.log
  echo "== $t: ${seconds}s, $(ls "$seeds" | wc -l) seeds"
  if "$build/bin/${t}_fuzz" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
      -print_final_stats=1 -artifact_prefix="$findings/" "$corpus" "$seeds" >"$log" 2>&1; then
    grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$log" | tr '\n' ' '
    echo
  else
    echo "!! $t: finding (log: $log; inputs: $findings/)"
    grep -E "ERROR|runtime error|SUMMARY|terminate|Test unit written" "$log" | head -20 || true
    failed+=("$t")
  fi
done

if ((${#failed[@]})); then
  echo "fuzz.sh: findings in: ${failed[*]}" >&2
  exit 1
fi
echo "fuzz.sh: no findings (${seconds}s per target: $targets)"
