#!/usr/bin/env bash
# Line coverage of the decoder and common/ from the fuzz corpora: builds the replay programs
# (fuzz/driver_main.cpp, no libFuzzer) with clang source-based coverage, runs each decoder
# target on its generated seeds and its fuzz/regressions/ inputs (plus any extra corpus
# directories given, e.g. build-fuzz/corpus), and prints llvm-cov's report for
# decoder/ and common/ (sources and headers).
#
# Usage: fuzz/coverage.sh [-b BUILD_DIR] [EXTRA_CORPUS_ROOT...]
#   BUILD_DIR          default build-cov at the repository root
#   EXTRA_CORPUS_ROOT  a directory with one subdirectory per target (fuzz_<t>/), as
#                      fuzz/run.sh leaves in BUILD_DIR/corpus
# Needs clang, llvm-profdata and llvm-cov of the same version (Debian: clang, llvm).
# The last line is "decoder+common line coverage: NN.NN% (covered/total lines)".
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="$root/build-cov"
if [ "${1:-}" = "-b" ]; then build="$(realpath -m "$2")"; shift 2; fi
extra=("$@")
targets=(fuzz_decode_oneshot fuzz_decode_oneshot_nocrc fuzz_decode_stream fuzz_sizing fuzz_header fuzz_records)
cov="-fprofile-instr-generate -fcoverage-mapping"

CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Debug \
  "-DCMAKE_C_FLAGS=$cov" "-DCMAKE_CXX_FLAGS=$cov" "-DCMAKE_EXE_LINKER_FLAGS=-fprofile-instr-generate" \
  -DSTRATA_BUILD_EXAMPLES=OFF >/dev/null
cmake --build "$build" --target "${targets[@]}" fuzz_seeds -j "$(nproc)" >/dev/null

prof="$build/profiles"
rm -rf "$prof"
mkdir -p "$prof"
objects=()
for t in "${targets[@]}"; do
  dirs=("$build/fuzz/seeds/$t" "$root/fuzz/regressions/$t")
  for e in "${extra[@]}"; do [ -d "$e/$t" ] && dirs+=("$e/$t"); done
  LLVM_PROFILE_FILE="$prof/$t-%p.profraw" "$build/fuzz/$t" "${dirs[@]}" 2>/dev/null | tail -1
  objects+=(-object "$build/fuzz/$t")
done
llvm-profdata merge -sparse "$prof"/*.profraw -o "$prof/merged.profdata"
# The first -object is positional in llvm-cov; the others follow as -object.
report=$(llvm-cov report "${objects[@]:1}" -instr-profile="$prof/merged.profdata" \
  "$root/decoder/src" "$root/decoder/include" "$root/common/src" "$root/common/include")
echo "$report"
# TOTAL row: regions, missed, cover, functions, missed, executed, lines, missed, cover, ...
read -r lines missed < <(echo "$report" | awk '$1 == "TOTAL" { print $8, $9 }')
awk -v l="$lines" -v m="$missed" 'BEGIN { printf "decoder+common line coverage: %.2f%% (%d/%d lines)\n", 100 * (l - m) / l, l - m, l }'
echo "per-line view: llvm-cov show ${objects[*]:1} -instr-profile=$prof/merged.profdata $root/common/src/levels.h"
