#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, -DSTRATA_FUZZ=ON, ASan + UBSan) into build-fuzz/,
# generates the seed corpora, and runs each chosen target for a fixed time.
#
# Usage: fuzz/run.sh [-s SECONDS] [-b BUILD_DIR] [-k] [TARGET...] [-- LIBFUZZER_FLAGS...]
#   TARGET   fuzz_decode_oneshot, fuzz_decode_oneshot_nocrc, fuzz_decode_stream, fuzz_sizing,
#            fuzz_header, fuzz_records, fuzz_roundtrip, fuzz_roundtrip_seams,
#            fuzz_mesh_parsers, or "all". Default: the six decoder targets (all but the last two).
#   -s       seconds per target (default 60)
#   -b       build directory (default build-fuzz at the repository root)
#   -k       keep going after a crash (-fork=1 -ignore_crashes=1): every crash is saved, and
#            the run lasts the whole time, so throughput is measured even on a buggy target
# The corpus a run grows is kept in BUILD_DIR/corpus/<target>/ (first directory given to
# libFuzzer, next to the seeds), crashes go to BUILD_DIR/artifacts/<target>/. The last lines are one markdown
# table row per target: date, target, seconds, executions, exec/s, result.
set -uo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
seconds=60
build="$root/build-fuzz"
targets=()
extra=()
keep=()
while [ $# -gt 0 ]; do
  case "$1" in
    -s) seconds="$2"; shift 2 ;;
    -b) build="$(realpath -m "$2")"; shift 2 ;;
    -k) keep=(-fork=1 -ignore_crashes=1); shift ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    --) shift; extra=("$@"); break ;;
    all) targets+=(fuzz_decode_oneshot fuzz_decode_oneshot_nocrc fuzz_decode_stream fuzz_sizing fuzz_header fuzz_records fuzz_roundtrip fuzz_roundtrip_seams fuzz_mesh_parsers); shift ;;
    *) targets+=("$1"); shift ;;
  esac
done
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_decode_oneshot fuzz_decode_oneshot_nocrc fuzz_decode_stream fuzz_sizing fuzz_header fuzz_records)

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
  # Not fuzz/regressions/: while a bug there is open it would stop every run at once (CTest
  # and the replay command in fuzz/README.md cover them).
  [ -d "$build/fuzz/seeds/$t" ] && dirs+=("$build/fuzz/seeds/$t")
  touch "$art/.start"
  # The decoder targets must stay fast (1 s per input). The round-trip targets run the whole
  # encoder, passes and verification included, on each input: half a second of CPU on some
  # inputs, so a loaded machine (a CI run beside them) needs more room.
  case "$t" in fuzz_roundtrip*) timeout=10 ;; *) timeout=1 ;; esac
  echo "== $t: ${seconds}s, log $log"
  start=$SECONDS
  "$build/fuzz/$t" "${dirs[@]}" -dict="$root/fuzz/strata.dict" -max_total_time="$seconds" \
    -rss_limit_mb=2048 -timeout="$timeout" -print_final_stats=1 -artifact_prefix="$art/" "${keep[@]}" "${extra[@]}" >"$log" 2>&1
  rc=$?
  ran=$((SECONDS - start))  # wall time: shorter than asked when a crash ends the run
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  if [ -z "$execs" ]; then  # -fork mode has no final stats: "#EXECS: cov: ... time: Ns job: ..."
    execs=$(grep -E '^#[0-9]+: cov:' "$log" | tail -1 | sed -E 's/^#([0-9]+):.*/\1/')
    [ -n "$execs" ] && [ "$ran" -gt 0 ] && rate=$((execs / ran))
  fi
  crashes=$(find "$art" -maxdepth 1 -type f -newer "$art/.start" \( -name 'crash-*' -o -name 'timeout-*' -o -name 'oom-*' -o -name 'leak-*' \) | wc -l)
  result="no crash"
  if [ $rc -ne 0 ] || [ "$crashes" -gt 0 ]; then
    status=1
    crash=$(ls -t "$art" 2>/dev/null | grep -v '^\.' | head -1)
    result="FAILED (exit $rc, $crashes artifact(s)${crash:+, newest $art/$crash})"
    grep -m1 -E "ERROR: |runtime error|invariant violated|deadly signal" "$log" || true
    [ -n "$crash" ] && echo "   minimize: $build/fuzz/$t -minimize_crash=1 -runs=100000 -exact_artifact_path=$root/fuzz/regressions/$t/NAME $art/$crash"
  fi
  echo "   executions ${execs:-?}, ${rate:-?} exec/s: $result"
  rows+=("| $(date +%F) | $t | $ran | ${execs:-?} | ${rate:-?} | $result |")
done
echo
echo "| date | target | seconds | executions | exec/s | result |"
echo "|---|---|--:|--:|--:|---|"
printf '%s\n' "${rows[@]}"
exit $status
