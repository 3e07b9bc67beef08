#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, -DSTRATA_FUZZ=ON, ASan + UBSan) into build-fuzz/,
# generates the seed corpora, and runs each chosen target for a fixed time.
#
# Usage: fuzz/run.sh [-s SECONDS] [-b BUILD_DIR] [TARGET...] [-- LIBFUZZER_FLAGS...]
#   TARGET   fuzz_decode_oneshot, fuzz_decode_oneshot_nocrc, fuzz_header, fuzz_roundtrip,
#            fuzz_mesh_parsers, or "all". Default: the decoder targets (the first three).
#   -s       seconds per target (default 60)
#   -b       build directory (default build-fuzz at the repository root)
# The corpus a run grows is kept in BUILD_DIR/corpus/<target>/ (first directory given to
# libFuzzer), crashes go to BUILD_DIR/artifacts/<target>/. The last lines are one markdown
# table row per target: date, target, seconds, executions, exec/s, result.
set -uo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
seconds=60
build="$root/build-fuzz"
targets=()
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    -s) seconds="$2"; shift 2 ;;
    -b) build="$(realpath -m "$2")"; shift 2 ;;
    -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
    --) shift; extra=("$@"); break ;;
    all) targets+=(fuzz_decode_oneshot fuzz_decode_oneshot_nocrc fuzz_header fuzz_roundtrip fuzz_mesh_parsers); shift ;;
    *) targets+=("$1"); shift ;;
  esac
done
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_decode_oneshot fuzz_decode_oneshot_nocrc fuzz_header)

CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DSTRATA_FUZZ=ON -DSTRATA_SANITIZE=address,undefined -DSTRATA_BUILD_TESTS=OFF >/dev/null || exit 1
cmake --build "$build" --target "${targets[@]}" fuzz_seeds -j "$(nproc)" || exit 1

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:detect_stack_use_after_return=1:allocator_may_return_null=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
rows=()
status=0
for t in "${targets[@]}"; do
  corpus="$build/corpus/$t" art="$build/artifacts/$t" log="$build/logs/$t.log"
  mkdir -p "$corpus" "$art" "$(dirname "$log")"
  dirs=("$corpus")
  for d in "$build/fuzz/seeds/$t" "$root/fuzz/regressions/$t"; do [ -d "$d" ] && dirs+=("$d"); done
  echo "== $t: ${seconds}s, log $log"
  "$build/fuzz/$t" "${dirs[@]}" -dict="$root/fuzz/strata.dict" -max_total_time="$seconds" \
    -rss_limit_mb=2048 -timeout=1 -print_final_stats=1 -artifact_prefix="$art/" "${extra[@]}" >"$log" 2>&1
  rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  result="no crash"
  if [ $rc -ne 0 ]; then
    status=1
    crash=$(ls -t "$art" 2>/dev/null | head -1)
    result="FAILED (exit $rc${crash:+, $art/$crash})"
    grep -m1 -E "ERROR: |runtime error|invariant violated|deadly signal" "$log" || true
    [ -n "$crash" ] && echo "   minimize: $build/fuzz/$t -minimize_crash=1 -runs=100000 -exact_artifact_path=$root/fuzz/regressions/$t/NAME $art/$crash"
  fi
  echo "   executions ${execs:-?}, ${rate:-?} exec/s: $result"
  rows+=("| $(date +%F) | $t | $seconds | ${execs:-?} | ${rate:-?} | $result |")
done
echo
echo "| date | target | seconds | executions | exec/s | result |"
echo "|---|---|--:|--:|--:|---|"
printf '%s\n' "${rows[@]}"
exit $status
