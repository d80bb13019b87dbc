#!/usr/bin/env bash
# Time-boxed fuzzing of every parser of untrusted input (tests/fuzz): builds the `fuzz` preset
# (clang, libFuzzer, ASan + UBSan) and runs each target for SECONDS (default 60) on one core,
# starting from the seed corpus tests/fuzz/corpus/<target>/ (new inputs go to
# build/fuzz/corpus/<target>/, crashes to build/fuzz/findings/<target>/). Prints one line per
# target: executions, corpus size, crashes. Exit 1 if any target crashed, leaked or timed out.
#   scripts/fuzz.sh [SECONDS] [TARGET...]     e.g. scripts/fuzz.sh 60 ply exr
set -uo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
targets=("$@")
((${#targets[@]})) || targets=(obj ply gltf json tungsten texture exr pfm options nodes camera)

cmake --preset fuzz >/dev/null || exit 1
cmake --build --preset fuzz -j2 >/dev/null || { echo "fuzz build failed"; exit 1; }

# Allocations are bounded by the memory budget (util/memory_budget.h), kept below libFuzzer's limit.
export METROLUX_MEMORY_BUDGET=${METROLUX_MEMORY_BUDGET:-1G}
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
failed=0
printf '%-9s %12s %8s %8s\n' target executions corpus crashes
for t in "${targets[@]}"; do
  work=build/fuzz/corpus/$t findings=build/fuzz/findings/$t log=build/fuzz/fuzz_$t.log
  mkdir -p "$work" "$findings"
  # Dictionary: tests/fuzz/dict/numbers.dict plus the target's own (tungsten and texture share json's).
  dict=build/fuzz/fuzz_$t.dict
  own=$t; [[ $t == tungsten || $t == texture || $t == camera ]] && own=json; [[ $t == nodes ]] && own=gltf
  cat tests/fuzz/dict/numbers.dict $( [[ -f tests/fuzz/dict/$own.dict ]] && echo tests/fuzz/dict/$own.dict ) >"$dict"
  build/fuzz/tests/fuzz/fuzz_"$t" "$work" tests/fuzz/corpus/"$t" -dict="$dict" -max_total_time="$seconds" -timeout=10 \
    -rss_limit_mb=4096 -malloc_limit_mb=4096 -max_len=16384 -close_fd_mask=3 -print_final_stats=1 \
    -artifact_prefix="$findings/" >"$log" 2>&1
  rc=$?
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  crashes=$(find "$findings" -type f | wc -l)
  printf '%-9s %12s %8s %8s\n' "$t" "${execs:-?}" "$(find "$work" -type f | wc -l)" "$crashes"
  if ((rc != 0 || crashes > 0)); then
    failed=1
    echo "  $t: libFuzzer exit $rc; see $log and $findings/"
  fi
done
exit $failed
