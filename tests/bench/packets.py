#!/usr/bin/env python3
"""What a packet bound (`strata encode --max-packet-bytes N`) costs and gives, per corpus mesh.

    python3 tests/bench/packets.py STRATA CORPUS_DIR [--md OUT.md] [--bounds 16384,8192,4096,2048]
                                   [--rounds R] [--no-normals]
                                   [--seams-obj DIR] [--seams-bounds 4096,2048,1024]

STRATA: the `strata` tool of a Release build. Per mesh (default options otherwise, 12 bits), and
again with per-vertex normals (the area-weighted normals of its own triangles, in a PLY; coded
at the finest level, the default, so a bound puts them into normals packets, format 2.12) unless
--no-normals, the unbounded progressive stream and one stream per bound N:
  * its bytes against the unbounded stream's, its levels, its largest packet (the header's
    max_packet_bytes) and the streaming decoder's workspace (`strata info --json`);
  * `strata bench`'s full-decode time and its longest strata_decoder_step call (one packet per
    call, no work budget), in R alternating rounds against the unbounded stream (the median of
    the per-round ratios);
  * or, when the encoder refuses the bound, the packet it names (the base or the layering packet,
    which are not levels and are never cut).
With --seams-obj, a third table: the OBJ files of DIR (the seams bench's, per-corner normals and
box-mapped uvs: `SEAMS_OBJ_DIR=DIR BENCH=seams tests/bench/run.sh` writes them; not the
*_positions.obj ones) at the --seams-bounds, where every level also codes its corners' wedges
(format 2.13's wedge history makes the ones a level leaves alone cheap).
Medians over the meshes that met every bound.
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile

from predictors import read_off, write_ply_with_attributes


def run(cmd):
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


def info(strata, path):
    return json.loads(run([strata, "info", path, "--json"]))


def bench(strata, path):
    return json.loads(run([strata, "bench", path, "--json", "--repeat", "9"]))


def table(rows, bounds, normals, off=False):
    """The per-mesh table and the per-bound summary lines (off: a column for the stream with
    --wedge-history off, its bytes over the unbounded stream's, or its refusal)."""
    out = []
    head = "| mesh | triangles | bytes | levels | largest packet |"
    sep = "|---|--:|--:|--:|--:|"
    for n in bounds:
        head += " %d: bytes ratio | levels |%s largest | decode | longest step |" % (n, " normals packets |" if normals else "")
        sep += "--:|--:|--:|--:|--:|" + ("--:|" if normals else "")
        if off:
            head += " history off |"
            sep += "--:|"
    out += [head, sep]
    for r in rows:
        line = "| %s | %d | %d | %d | %d |" % (r["mesh"], r["triangles"], r["bytes"], r["levels"], r["max_packet"])
        for n in bounds:
            b = r["bounds"][n]
            if "refused" in b:
                line += " refused: %s | | | | |%s" % (b["refused"], " |" if normals else "")
            else:
                line += " %.4f | %d |%s %d | %.2f | %.2f |" % (b["ratio"], b["levels"],
                                                              (" %d |" % b["normal_packets"]) if normals else "",
                                                              b["max_packet"], b["decode_ratio"], b["step_ratio"])
            if off:
                line += " %s |" % (("%.4f" % b["off"]) if isinstance(b["off"], float) else "refused")
        out.append(line)
    out.append("")
    for n in bounds:
        met = [r["bounds"][n] for r in rows if "refused" not in r["bounds"][n]]
        # the streams the bound changed: an unbounded packet over it
        cut = [r["bounds"][n] for r in rows if "refused" not in r["bounds"][n] and r["max_packet"] > n]
        if not met:
            continue
        line = ("- **%d bytes**: met on %d of %d meshes; on the %d with a larger packet, the median bytes ratio %.4f (largest %.4f), "
                "decode time %.2f, longest step %.2f, streaming workspace %.4f" %
                (n, len(met), len(rows), len(cut), statistics.median(b["ratio"] for b in cut) if cut else 1.0,
                 max(b["ratio"] for b in cut) if cut else 1.0,
                 statistics.median(b["decode_ratio"] for b in cut) if cut else 1.0,
                 statistics.median(b["step_ratio"] for b in cut) if cut else 1.0,
                 statistics.median(b["workspace_ratio"] for b in cut) if cut else 1.0))
        refused = [(r["mesh"], r["bounds"][n]["refused"]) for r in rows if "refused" in r["bounds"][n]]
        if refused:
            line += "; refused on " + ", ".join("%s (%s)" % x for x in refused)
        if off:
            line += "; with `--wedge-history off` met on %d" % sum(isinstance(r["bounds"][n]["off"], float) for r in rows)
        out.append(line + ".")
    out.append("")
    return out


def main():
    args = sys.argv[1:]
    if len(args) < 2:
        print(__doc__, file=sys.stderr)
        return 2

    def opt(name, default=None):
        return args[args.index(name) + 1] if name in args else default

    strata, corpus = args[0], args[1]
    md = opt("--md")
    bounds = [int(x) for x in opt("--bounds", "16384,8192,4096,2048").split(",")]
    rounds = int(opt("--rounds", "3"))
    meshes = sorted(f for f in os.listdir(corpus) if f.endswith((".off", ".ply", ".obj")))
    with_normals = "--no-normals" not in args
    seams_dir = opt("--seams-obj")
    seams_bounds = [int(x) for x in opt("--seams-bounds", "4096,2048,1024").split(",")]

    def sweep(src, stem, tmp, bounds=bounds, off=False):
        base = os.path.join(tmp, stem + ".strata")
        run([strata, "encode", src, "-o", base, "--no-verify"])
        u = info(strata, base)
        row = {"mesh": stem, "triangles": u["triangles"], "bytes": u["bytes"], "levels": len(u["levels"]),
               "max_packet": u["max_packet_bytes"], "bounds": {}}
        for n in bounds:
            dst = os.path.join(tmp, "%s.%d.strata" % (stem, n))
            was = None
            if off:  # (2.12's corner wedges: the bytes ratio, or None when refused)
                q = subprocess.run([strata, "encode", src, "-o", dst, "--no-verify", "--max-packet-bytes", str(n),
                                    "--wedge-history", "off"], capture_output=True, text=True)
                was = info(strata, dst)["bytes"] / u["bytes"] if q.returncode == 0 else None
            p = subprocess.run([strata, "encode", src, "-o", dst, "--no-verify", "--max-packet-bytes", str(n)],
                               capture_output=True, text=True)
            if p.returncode != 0:
                msg = p.stderr.strip().splitlines()[-1]
                tag = "--max-packet-bytes %d: " % n
                what = (msg.split(tag, 1)[1] if tag in msg else msg).split(" (")[0]
                row["bounds"][n] = {"refused": what, "off": was}
                continue
            b = info(strata, dst)
            dec, step = [], []
            for _ in range(rounds):  # alternating, so that the machine's noise falls on both alike
                x, y = bench(strata, base), bench(strata, dst)
                dec.append(y["decode_ms"] / x["decode_ms"])
                step.append(y["step_max_call_ms"] / x["step_max_call_ms"])
            row["bounds"][n] = {
                "bytes": b["bytes"], "levels": len(b["levels"]), "max_packet": b["max_packet_bytes"],
                "normal_packets": b.get("normal_packets", 0),
                "ratio": b["bytes"] / u["bytes"], "workspace": b["streaming_workspace_bytes"],
                "workspace_ratio": b["streaming_workspace_bytes"] / u["streaming_workspace_bytes"],
                "decode_ratio": statistics.median(dec), "step_ratio": statistics.median(step), "off": was}
        print(stem, json.dumps(row["bounds"]), file=sys.stderr)
        return row

    rows, nrows, srows = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        for name in meshes:
            src = os.path.join(corpus, name)
            stem = os.path.splitext(name)[0]
            rows.append(sweep(src, stem, tmp))
            if with_normals and name.endswith(".off"):
                ply = os.path.join(tmp, stem + "_normals.ply")
                write_ply_with_attributes(*read_off(src), ply, colors=False)
                nrows.append(sweep(ply, stem, tmp))
        if seams_dir:
            for name in sorted(f for f in os.listdir(seams_dir) if f.endswith(".obj") and not f.endswith("_positions.obj")):
                srows.append(sweep(os.path.join(seams_dir, name), os.path.splitext(name)[0], tmp, seams_bounds, True))

    out = ["# Packet bounds (`strata encode --max-packet-bytes N`)", "",
           "Generated by `tests/bench/packets.py` (`BENCH=packets tests/bench/run.sh`): the corpus with the",
           "default options, each mesh unbounded and with each bound. Bytes, levels and the largest packet",
           "are the streams'; the decode and step ratios are `strata bench`'s full-decode time and its",
           "longest `strata_decoder_step` call (one packet per call), bounded over unbounded, the median of",
           "%d alternating rounds. A bound the encoder refuses names the packet that cannot be cut." % rounds, ""]
    out += table(rows, bounds, False)
    if nrows:
        out += ["## With normals", "",
                "The same meshes with per-vertex normals (the area-weighted normals of their own triangles),",
                "coded at the finest level (the default): its packet holds every vertex's normal, so a bound",
                "below it puts the normals into normals packets after it (format 2.12); the column after the",
                "levels counts them.", ""]
        out += table(nrows, bounds, True)
    if srows:
        out += ["## With attribute seams", "",
                "The seams bench's OBJ files (per-corner normals at 45 degrees, box-mapped uvs): every level",
                "also codes the wedge of each of its seam corners, and a level's attribute section is not cut,",
                "so these bounds are smaller ones. Format 2.13's wedge history makes a corner the level left",
                "alone cost a fraction of a bit; the last column of each bound is the stream without it",
                "(`--wedge-history off`, 2.12's corners): its bytes over the unbounded stream's, or refused.", ""]
        out += table(srows, seams_bounds, True, True)
    text = "\n".join(out) + "\n"
    if md:
        with open(md, "w") as f:
            f.write(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
