#!/usr/bin/env bash
# The encoder's mesh readers on Debian's assimp-testmodels (its OFF, PLY, OBJ and STL files,
# valid and invalid/ ones): every file is encoded, or refused with one error line that names it
# and a non-zero exit. Run on the sanitizer build, no AddressSanitizer or UBSan report is
# allowed, and the peak resident memory of each run stays under 2 GiB.
#   fuzz/assimp_models.sh STRATA_BINARY [MODELS_DIR]   (default /usr/share/assimp/models)
set -uo pipefail
strata="${1:?usage: fuzz/assimp_models.sh STRATA_BINARY [MODELS_DIR]}"
dir="${2:-/usr/share/assimp/models}"
[ -d "$dir" ] || { echo "assimp_models.sh: no $dir (Debian package assimp-testmodels)" >&2; exit 2; }
command -v /usr/bin/time >/dev/null || { echo "assimp_models.sh: needs GNU time (Debian package 'time')" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
n=0 encoded=0 refused=0 bad=0
while IFS= read -r -d '' f; do
  n=$((n + 1))
  /usr/bin/time -f "%M" -o "$work/rss" "$strata" encode "$f" -o "$work/out.strata" >/dev/null 2>"$work/err"
  rc=$?
  rss=$(tail -n 1 "$work/rss")
  why=""
  if grep -q -e "AddressSanitizer" -e "runtime error" -e "LeakSanitizer" "$work/err"; then why="sanitizer report"
  elif [ "$rss" -gt 2097152 ]; then why="peak memory ${rss} KiB"
  elif [ $rc -ne 0 ]; then
    errors=$(grep -c "error:" "$work/err")
    if [ $rc -ge 128 ]; then why="killed by a signal (exit $rc)"
    elif [ "$errors" -ne 1 ]; then why="$errors error lines"
    elif ! grep "error:" "$work/err" | grep -qF -- "$f"; then why="the error does not name the file"
    fi
  elif [[ "$f" == */invalid/* ]]; then why="an invalid model was accepted"
  fi
  if [ -n "$why" ]; then
    bad=$((bad + 1))
    echo "FAIL $f: $why" >&2
    sed 's/^/    /' "$work/err" | head -20 >&2
  elif [ $rc -eq 0 ]; then encoded=$((encoded + 1))
  else
    refused=$((refused + 1))
    echo "   refused: $(grep "error:" "$work/err")"
  fi
done < <(find "$dir" -type f \( -iname '*.off' -o -iname '*.ply' -o -iname '*.obj' -o -iname '*.stl' \) -print0 | sort -z)
echo "assimp models: $n files, $encoded encoded, $refused refused cleanly, $bad failures"
[ "$n" -gt 0 ] && [ "$bad" -eq 0 ]
