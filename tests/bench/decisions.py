#!/usr/bin/env python3
"""How much of the decode the range coder's binary decisions take, against Draco's decode time.

    python3 tests/bench/decisions.py STRATA STRATA_COUNTING CORPUS_DIR [--draco-csv RESULTS.csv]
                                     [--md OUT.md] [--repeat R]

STRATA: the `strata` tool of a Release build; STRATA_COUNTING: the same tool built with
-DSTRATA_COUNT_DECISIONS=ON (the range decoder counts its decisions, common/src/rc.h). Per mesh,
for the single-rate and the progressive stream (default options otherwise, 12 bits), each in
the range profile and in the zstd profile (`--zstd`: the same symbols read as bytes, the same
mesh work):
  * the range decoder's adaptive decisions and equiprobable bits in one decode (counting build),
    and how many of the decisions code unsigned values (Exp-Golomb prefixes and mantissas);
  * the full-decode times of both profiles (`strata bench`'s medians, the Release build, in five
    alternating rounds: the median round);
  * the range profile's extra time per binary symbol, (range ms - zstd ms) / symbols (paired by
    round, the median), and the folder's median of it (streams of 5,000 triangles or more) times
    the symbols: what the binary decisions alone take, a floor for any decoder of this format
    that keeps the range coder;
  * with --draco-csv (strata_bench_corpus's results.csv, best from the same run): Draco speed 0's
    decode time, and the decisions' floor over half of it (issue 6's 2x target leaves the whole
    decode half of Draco's time: a ratio >= 1 means the decisions alone already miss it).
Medians over the folder.
"""
import csv
import json
import os
import statistics
import subprocess
import sys
import tempfile


def shown(path):
    """A path inside the repository as the repository names it (tests/bench/...), else as given."""
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    rel = os.path.relpath(os.path.abspath(path), root)
    return path if rel.startswith("..") else rel

MODES = [("single-rate", ["--single"]), ("progressive", [])]
ROUNDS = 5  # alternating range / zstd timings per stream, median of the rounds


def bench(strata, path, repeat):
    cmd = [strata, "bench", path, "--json"] + (["--repeat", str(repeat)] if repeat else [])
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def main():
    args = sys.argv[1:]
    if len(args) < 3:
        print(__doc__, file=sys.stderr)
        return 2

    def opt(name, default=None):
        return args[args.index(name) + 1] if name in args else default

    strata, counting, corpus = args[0], args[1], args[2]
    md, draco_csv, repeat = opt("--md"), opt("--draco-csv"), int(opt("--repeat", "0"))
    draco = {}
    if draco_csv:
        with open(draco_csv) as f:
            for row in csv.DictReader(f):
                if row.get("draco_s0_decode_ms"):
                    draco[row["mesh"]] = float(row["draco_s0_decode_ms"])
    meshes = sorted(f for f in os.listdir(corpus) if f.endswith((".off", ".ply", ".obj")))
    rows = {m: [] for m, _ in MODES}
    with tempfile.TemporaryDirectory() as tmp:
        for name in meshes:
            src = os.path.join(corpus, name)
            stem = os.path.splitext(name)[0]
            for mode, extra in MODES:
                paths = {}
                for prof, pflag in (("range", []), ("zstd", ["--zstd"])):
                    dst = os.path.join(tmp, "%s.%s.strata" % (stem, prof))
                    subprocess.run([strata, "encode", src, "-o", dst, "--no-verify"] + extra + pflag, check=True,
                                   capture_output=True)
                    paths[prof] = dst
                c = bench(counting, paths["range"], 1)
                decisions, direct = c["adaptive_decisions"], c["equiprobable_bits"]
                values, in_values = c["uint_values"], c["prefix_decisions"] + c["mantissa_decisions"]
                other = decisions - in_values - c["sign_decisions"]
                # Alternating rounds, so that the machine's noise falls on both profiles alike.
                times = {"range": [], "zstd": []}
                for _ in range(ROUNDS):
                    for prof in ("range", "zstd"):
                        times[prof].append(bench(strata, paths[prof], repeat)["decode_ms"])
                tris = c["triangles"]
                r_ms, z_ms = statistics.median(times["range"]), statistics.median(times["zstd"])
                diff = statistics.median(r - z for r, z in zip(times["range"], times["zstd"]))  # paired by round
                symbols = decisions + direct
                rows[mode].append(dict(mesh=stem, tris=tris, bytes=os.path.getsize(paths["range"]), decisions=decisions, direct=direct,
                                       symbols=symbols, per_tri=decisions / tris, r_ms=r_ms, z_ms=z_ms,
                                       values=values / tris, per_value=in_values / values if values else 0.0,
                                       other=other / tris, fewer=decisions / (values + other) if values + other else 0.0,
                                       ns=diff * 1e6 / symbols if symbols else 0.0, draco=draco.get(stem)))
    # One cost per symbol for the folder (the per-stream differences are noisy, most on the small
    # meshes): the median over the streams of at least 5,000 triangles, of both kinds.
    ns_all = [r["ns"] for m in rows for r in rows[m] if r["tris"] >= 5000] or [r["ns"] for m in rows for r in rows[m]]
    ns_med = statistics.median(ns_all)
    for m in rows:
        for r in rows[m]:
            r["floor"] = ns_med * r["symbols"] * 1e-6
            r["share"] = r["floor"] / r["r_ms"]
            r["vs"] = r["floor"] / (r["draco"] / 2) if r["draco"] else None
    out = ["# The range coder's decisions against the decode time", "",
           "Corpus `%s`, 12-bit positions, default options. decisions / bits: the range decoder's adaptive decisions "
           "and equiprobable bits in one decode (a `-DSTRATA_COUNT_DECISIONS=ON` build). range / zstd ms: "
           "full-decode times of the two entropy profiles (`strata bench`'s medians in five alternating rounds, the median round) (the zstd profile reads the same symbols as bytes and does "
           "the same mesh work). ns / symbol: the median over the rounds of range ms - zstd ms, over the decisions and bits. "
           "floor ms: the symbols times the folder's cost per symbol (%.2f ns, the median ns / symbol of the streams of "
           "5,000 triangles or more), what the binary decisions alone take; share: of the range decode. Draco s0 ms: "
           "its decode time from `%s`; floor / (Draco / 2): the decisions' floor over the whole decode time issue "
           "6's 2x target allows (>= 1: the decisions alone miss it). values / tri: the unsigned values (Exp-Golomb "
           "binarizations: counts, residual magnitudes) per triangle; decisions / value: their length-prefix and "
           "adaptive mantissa decisions (the sign is one more when nonzero); other / tri: the decisions outside values "
           "and signs (flags); decisions / (values + other): how many times fewer symbols an entropy layer would decode "
           "that codes a value as one symbol (its equiprobable bits and sign read as raw bits)." % (corpus, ns_med, shown(draco_csv) if draco_csv else "-"), ""]
    for mode, _ in MODES:
        out += ["## %s" % mode, "",
                "| mesh | triangles | bytes | decisions | bits | decisions / tri | range ms | zstd ms | ns / symbol | "
                "floor ms | share | Draco s0 ms | floor / (Draco / 2) | values / tri | decisions / value | other / tri | "
                "decisions / (values + other) |",
                "|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|"]
        for r in rows[mode]:
            out.append("| %s | %d | %d | %d | %d | %.1f | %.3f | %.3f | %.2f | %.3f | %.2f | %s | %s | %.2f | %.2f | %.2f | %.2f |" % (
                r["mesh"], r["tris"], r["bytes"], r["decisions"], r["direct"], r["per_tri"], r["r_ms"], r["z_ms"],
                r["ns"], r["floor"], r["share"], "%.3f" % r["draco"] if r["draco"] else "-",
                "%.2f" % r["vs"] if r["vs"] else "-", r["values"], r["per_value"], r["other"], r["fewer"]))
        med = lambda k: statistics.median([r[k] for r in rows[mode] if r[k] is not None] or [0])
        out.append("| **median** | | | | | %.1f | | | %.2f | | %.2f | | %s | %.2f | %.2f | %.2f | %.2f |" % (
            med("per_tri"), med("ns"), med("share"), "%.2f" % med("vs") if draco else "-", med("values"),
            med("per_value"), med("other"), med("fewer")))
        out.append("")
    text = "\n".join(out)
    print(text)
    if md:
        with open(md, "w") as f:
            f.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
