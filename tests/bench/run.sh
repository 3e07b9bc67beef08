#!/usr/bin/env bash
# Builds strata_bench_corpus in Release and runs it on the corpus.
#   tests/bench/run.sh [CORPUS_DIR] [extra bench options...]
# CORPUS_DIR defaults to ../shared/corpus (relative to the repo root); BUILD_DIR (environment)
# defaults to build-bench in the repo root. Writes tests/bench/results.md, results.csv and rd.csv
# (rate-distortion, one row per level; not rewritten with --no-rd).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
cd "$root"

corpus="${1:-../shared/corpus}"
[ $# -gt 0 ] && shift
build="${BUILD_DIR:-build-bench}"

generator=()
if [ ! -f "$build/CMakeCache.txt" ] && command -v ninja >/dev/null 2>&1; then generator=(-G Ninja); fi
cmake -S "$root" -B "$build" "${generator[@]}" -DSTRATA_BUILD_BENCH=ON -DCMAKE_BUILD_TYPE=Release \
  -DSTRATA_BUILD_TESTS=OFF >/dev/null
cmake --build "$build" --target strata_bench_corpus

status=0
"$build/tests/bench/strata_bench_corpus" "$corpus" --md "$here/results.md" --csv "$here/results.csv" \
  --rd-csv "$here/rd.csv" "$@" || status=$?
echo "wrote $here/results.md, $here/results.csv and $here/rd.csv" >&2
# 3: a mesh failed or a round trip was not exact (the results are still written).
exit $status
