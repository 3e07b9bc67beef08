#!/usr/bin/env bash
# The encoder on a large mesh: a generated torus of N triangles (default 1,000,000; a bumpy
# 1000 x 500 grid), encoded with the default options (contraction on, the stream verified by
# the real decoder) and with --no-verify. Reports the input triangles per second and the peak
# resident memory (GNU time), and writes tests/bench/big_mesh.md.
#   tests/bench/big_mesh.sh [STRATA_BINARY]     (default: build-bench/encoder/strata, built here)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
cd "$root"
strata="${1:-}"
if [ -z "$strata" ]; then
  build="${BUILD_DIR:-build-bench}"
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DSTRATA_BUILD_TESTS=OFF >/dev/null
  cmake --build "$build" --target strata >/dev/null
  strata="$build/encoder/strata"
fi
command -v /usr/bin/time >/dev/null || { echo "big_mesh.sh: needs GNU time (Debian package 'time')" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
python3 - "$work/torus.off" <<'PY'
import math, sys
n, m = 1000, 500
with open(sys.argv[1], "w") as f:
    f.write("OFF\n%d %d 0\n" % (n * m, 2 * n * m))
    for i in range(n):
        for j in range(m):
            u, v = 2 * math.pi * i / n, 2 * math.pi * j / m
            r = 1 + 0.3 * math.cos(v) + 0.02 * math.sin(7 * u) * math.cos(5 * v)
            f.write("%.6f %.6f %.6f\n" % (r * math.cos(u), r * math.sin(u), 0.3 * math.sin(v)))
    for i in range(n):
        for j in range(m):
            a, b, c, d = i * m + j, ((i + 1) % n) * m + j, ((i + 1) % n) * m + (j + 1) % m, i * m + (j + 1) % m
            f.write("3 %d %d %d\n3 %d %d %d\n" % (a, b, c, a, c, d))
PY
out="$here/big_mesh.md"
{
  echo "# The encoder on a 1,000,000-triangle mesh"
  echo
  echo "A generated bumpy torus (500,000 vertices), 12-bit positions, on $(nproc) cores; $(date -u +%Y-%m-%d)."
  echo
  echo "| options | seconds | input triangles / s | peak memory (MiB) | stream bytes |"
  echo "|---|--:|--:|--:|--:|"
} > "$out"
for opts in "" "--no-verify"; do
  /usr/bin/time -f "%e %M" -o "$work/time" "$strata" encode "$work/torus.off" -o "$work/torus.strata" $opts >/dev/null
  read -r secs kb < "$work/time"
  bytes=$(stat -c %s "$work/torus.strata")
  python3 -c "import sys; s=float('$secs'); print('| default %s | %.2f | %.0f | %.0f | %s |' % ('$opts', s, 1e6 / s, $kb / 1024, '$bytes'))" >> "$out"
done
cat "$out"
