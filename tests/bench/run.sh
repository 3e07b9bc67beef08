#!/usr/bin/env bash
# Builds the corpus benchmarks in Release and runs them on the corpus.
#   tests/bench/run.sh [CORPUS_DIR] [extra strata_bench_corpus options...]
# CORPUS_DIR defaults to ../shared/corpus (relative to the repo root); BUILD_DIR (environment)
# defaults to build-bench in the repo root. BENCH (environment): "corpus", "rd", "attributes",
# "seams", "decisions", "packets", "budget", "geomorph" or "all" (the default) picks the programs:
#   strata_bench_corpus (Strata vs Draco) writes tests/bench/results.md, results.csv and rd.csv
#     (rate-distortion, one row per level; not rewritten with --no-rd);
#   strata_bench_rd (Strata's levels vs meshoptimizer) writes tests/bench/rd.md and rd.png and
#     merges its rows (strata_progressive, meshopt_full, meshopt_lod) into rd.csv;
#   strata_bench_attributes (normals and colors, Strata vs Draco at 10/12/14 position bits) writes
#     tests/bench/attributes.md and attributes.csv;
#   strata_bench_seams (per-corner normals and uvs in OBJ files, Strata vs Draco) writes
#     tests/bench/seams.md and seams.csv.
#     SEAMS_OBJ_DIR (environment): keep the OBJ files it writes there (the pictures' inputs).
#   decisions.py (the range coder's decisions against the decode time and Draco's, from
#     results.csv) writes tests/bench/decisions.md; it also builds the tool with
#     -DSTRATA_COUNT_DECISIONS=ON in BUILD_DIR-count.
#   packets.py (what `strata encode --max-packet-bytes N` costs in bytes, decode time and step
#     latency) writes tests/bench/packets.md; with SEAMS_OBJ_DIR also over the seams bench's OBJ
#     files there (written by BENCH=seams with the same SEAMS_OBJ_DIR).
#   budget.py (the longest strata_decoder_step_budget call against the longest packet, for
#     progressive, single-rate and topology-preserving streams) writes tests/bench/budget.md;
#     with SEAMS_OBJ_DIR also over the OBJ files there.
#   strata_bench_geomorph (each level's geomorph start against the level before, in pictures)
#     writes tests/bench/geomorph.md and geomorph.csv.
# The extra options go to strata_bench_corpus, or to strata_bench_attributes with BENCH=attributes.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
cd "$root"

corpus="${1:-../shared/corpus}"
[ $# -gt 0 ] && shift
build="${BUILD_DIR:-build-bench}"
which="${BENCH:-all}"
case "$which" in corpus|rd|attributes|seams|decisions|packets|budget|geomorph|all) ;; *) echo "run.sh: BENCH must be corpus, rd, attributes, seams, decisions, packets, budget, geomorph or all, not '$which'" >&2; exit 2;; esac

generator=()
if [ ! -f "$build/CMakeCache.txt" ] && command -v ninja >/dev/null 2>&1; then generator=(-G Ninja); fi
cmake -S "$root" -B "$build" "${generator[@]}" -DSTRATA_BUILD_BENCH=ON -DCMAKE_BUILD_TYPE=Release \
  -DSTRATA_BUILD_TESTS=OFF >/dev/null
targets=()
case "$which" in corpus|all) targets+=(strata_bench_corpus);; esac
case "$which" in rd|all) targets+=(strata_bench_rd);; esac
case "$which" in attributes|all) targets+=(strata_bench_attributes);; esac
case "$which" in seams|all) targets+=(strata_bench_seams);; esac
case "$which" in geomorph|all) targets+=(strata_bench_geomorph);; esac
case "$which" in decisions|packets|budget|all) targets+=(strata);; esac
cmake --build "$build" --target "${targets[@]}"

status=0
if [ "$which" = corpus ] || [ "$which" = all ]; then
  "$build/tests/bench/strata_bench_corpus" "$corpus" --md "$here/results.md" --csv "$here/results.csv" \
    --rd-csv "$here/rd.csv" "$@" || status=$?
  echo "wrote $here/results.md, $here/results.csv and $here/rd.csv" >&2
fi
if [ "$which" = rd ] || [ "$which" = all ]; then
  "$build/tests/bench/strata_bench_rd" "$corpus" --md "$here/rd.md" --rd-csv "$here/rd.csv" \
    --plot "$here/rd.png" >/dev/null || { s=$?; [ $status -eq 0 ] && status=$s; }
  echo "wrote $here/rd.md and $here/rd.png, merged meshoptimizer rows into $here/rd.csv" >&2
fi
if [ "$which" = attributes ] || [ "$which" = all ]; then
  extra=()
  [ "$which" = attributes ] && extra=("$@")
  "$build/tests/bench/strata_bench_attributes" "$corpus" --md "$here/attributes.md" --csv "$here/attributes.csv" \
    "${extra[@]}" >/dev/null || { s=$?; [ $status -eq 0 ] && status=$s; }
  echo "wrote $here/attributes.md and $here/attributes.csv" >&2
fi
if [ "$which" = seams ] || [ "$which" = all ]; then
  keep=()
  [ -n "${SEAMS_OBJ_DIR:-}" ] && { mkdir -p "$SEAMS_OBJ_DIR"; keep=(--obj-dir "$SEAMS_OBJ_DIR"); }
  "$build/tests/bench/strata_bench_seams" "$corpus" --obj "$root/tests/data/example/uv_sphere.obj" --md "$here/seams.md" \
    --csv "$here/seams.csv" "${keep[@]}" >/dev/null || { s=$?; [ $status -eq 0 ] && status=$s; }
  echo "wrote $here/seams.md and $here/seams.csv" >&2
fi
if [ "$which" = decisions ] || [ "$which" = all ]; then
  gen_count=()
  if [ ! -f "$build-count/CMakeCache.txt" ] && command -v ninja >/dev/null 2>&1; then gen_count=(-G Ninja); fi
  cmake -S "$root" -B "$build-count" "${gen_count[@]}" -DSTRATA_COUNT_DECISIONS=ON -DCMAKE_BUILD_TYPE=Release \
    -DSTRATA_BUILD_TESTS=OFF -DSTRATA_BUILD_EXAMPLES=OFF >/dev/null
  cmake --build "$build-count" --target strata
  python3 "$here/decisions.py" "$build/encoder/strata" "$build-count/encoder/strata" "$corpus" \
    --draco-csv "$here/results.csv" --md "$here/decisions.md" >/dev/null || { s=$?; [ $status -eq 0 ] && status=$s; }
  echo "wrote $here/decisions.md" >&2
fi
if [ "$which" = packets ] || [ "$which" = all ]; then
  seams=()
  [ -n "${SEAMS_OBJ_DIR:-}" ] && seams=(--seams-obj "$SEAMS_OBJ_DIR")
  python3 "$here/packets.py" "$build/encoder/strata" "$corpus" --md "$here/packets.md" "${seams[@]}" >/dev/null ||
    { s=$?; [ $status -eq 0 ] && status=$s; }
  echo "wrote $here/packets.md" >&2
fi
if [ "$which" = budget ] || [ "$which" = all ]; then
  seams=()
  [ -n "${SEAMS_OBJ_DIR:-}" ] && seams=(--seams-obj "$SEAMS_OBJ_DIR")
  python3 "$here/budget.py" "$build/encoder/strata" "$corpus" --md "$here/budget.md" "${seams[@]}" >/dev/null ||
    { s=$?; [ $status -eq 0 ] && status=$s; }
  echo "wrote $here/budget.md" >&2
fi
if [ "$which" = geomorph ] || [ "$which" = all ]; then
  "$build/tests/bench/strata_bench_geomorph" "$corpus" --md "$here/geomorph.md" --csv "$here/geomorph.csv" >/dev/null ||
    { s=$?; [ $status -eq 0 ] && status=$s; }
  echo "wrote $here/geomorph.md and $here/geomorph.csv" >&2
fi
# 3: a mesh failed or a round trip was not exact (the results are still written).
exit $status
