#!/usr/bin/env python3
"""The separate bit budgets (`strata encode --bits B --bits-coarse C`, the paper's Section 5)
against one budget for every vertex, on a folder of meshes.

    python3 tests/bench/bits_coarse.py STRATA_BINARY CORPUS_DIR [--md OUT.md]

Per mesh: the stream bytes at --bits 10, at --bits 10 --bits-coarse 12 (the paper's setting),
at --bits 12, and at --bits 12 --bits-coarse 14; then the ratios and their medians. Default
options otherwise (progressive, contraction on).
"""
import os
import statistics
import subprocess
import sys
import tempfile

SETTINGS = [("10", ["--bits", "10"]), ("10 / coarse 12", ["--bits", "10", "--bits-coarse", "12"]),
            ("12", ["--bits", "12"]), ("12 / coarse 14", ["--bits", "12", "--bits-coarse", "14"])]


def main():
    if len(sys.argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    strata, corpus = sys.argv[1], sys.argv[2]
    md = sys.argv[sys.argv.index("--md") + 1] if "--md" in sys.argv else None
    meshes = sorted(f for f in os.listdir(corpus) if f.endswith((".off", ".ply", ".obj")))
    rows, r1, r2, r3 = [], [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        for name in meshes:
            sizes = []
            for _, extra in SETTINGS:
                dst = os.path.join(tmp, "x.strata")
                subprocess.run([strata, "encode", os.path.join(corpus, name), "-o", dst, "--no-verify"] + extra,
                               check=True, capture_output=True)
                sizes.append(os.path.getsize(dst))
            a, b, c, d = sizes
            r1.append(b / a)
            r2.append(b / c)
            r3.append(d / c)
            rows.append((name, a, b, c, d, b / a, b / c, d / c))
    out = ["# Separate bit budgets (--bits-coarse)", "",
           "Stream bytes, default options otherwise. `10 / coarse 12`: the base and the contraction levels on "
           "12 bits, the vertices the layering levels add on 10 (the paper's Section 5 setting).", "",
           "| mesh | 10 | 10 / coarse 12 | 12 | 12 / coarse 14 | (10/c12) / 10 | (10/c12) / 12 | (12/c14) / 12 |",
           "|---|--:|--:|--:|--:|--:|--:|--:|"]
    for r in rows:
        out.append("| %s | %d | %d | %d | %d | %.3f | %.3f | %.3f |" % r)
    out.append("| median | | | | | %.3f | %.3f | %.3f |" % (statistics.median(r1), statistics.median(r2),
                                                           statistics.median(r3)))
    text = "\n".join(out) + "\n"
    print(text)
    if md:
        with open(md, "w") as f:
            f.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
