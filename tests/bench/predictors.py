#!/usr/bin/env python3
"""The predictor table: every predictor switch of `strata encode`, fixed, against the default
(the encoder's per-level choice), on a folder of meshes.

    python3 tests/bench/predictors.py STRATA_BINARY CORPUS_DIR [--md OUT.md]

Positions: `--intra-predictor 0..3` (the intra-layer rounds' predictor; FORMAT.md, "Intra-layer
rounds") against `auto`, default options otherwise (progressive, contraction on, 12 bits).

Attributes: the corpus has no normals and one constant color, so each mesh gets per-vertex
normals computed from its own triangles (area-weighted face normals, what an importer would
compute) and colors from those normals (n * 0.5 + 0.5, a smooth field), written to a PLY in a
temporary folder; then `--attribute-predictor 0..3` against `auto`. The table gives the
attribute bytes (`strata encode` prints them) per setting.
"""
import math
import os
import re
import subprocess
import sys
import tempfile


def encode(strata, src, dst, extra):
    out = subprocess.run([strata, "encode", src, "-o", dst, "--no-verify"] + extra, check=True,
                         capture_output=True, text=True).stdout
    total = os.path.getsize(dst)
    m = re.search(r"attributes:.* (\d+) bytes", out)
    return total, int(m.group(1)) if m else 0


def read_off(path):
    with open(path) as f:
        tok = f.read().split()
    i = 1 if tok[0].endswith("OFF") else 0
    nv, nf = int(tok[i]), int(tok[i + 1])
    i += 3
    per = None
    # COFF lines carry 7 numbers, OFF 3: find the stride from the face section's start.
    for stride in (3, 6, 7):
        j = i + nv * stride
        if j < len(tok) and tok[j] == "3":
            per = stride
            break
    pos = [tuple(float(tok[i + k * per + c]) for c in range(3)) for k in range(nv)]
    i += nv * per
    faces = []
    for _ in range(nf):
        n = int(tok[i])
        ids = [int(x) for x in tok[i + 1:i + 1 + n]]
        for k in range(1, n - 1):
            faces.append((ids[0], ids[k], ids[k + 1]))
        i += 1 + n
    return pos, faces


def write_ply_with_attributes(pos, faces, path, colors=True):
    """An ASCII PLY with each vertex's area-weighted normal, normalized, and, with colors, the
    color n * 0.5 + 0.5."""
    acc = [[0.0, 0.0, 0.0] for _ in pos]
    for a, b, c in faces:
        pa, pb, pc = pos[a], pos[b], pos[c]
        e = [pb[k] - pa[k] for k in range(3)]
        f = [pc[k] - pa[k] for k in range(3)]
        n = (e[1] * f[2] - e[2] * f[1], e[2] * f[0] - e[0] * f[2], e[0] * f[1] - e[1] * f[0])
        for v in (a, b, c):
            for k in range(3):
                acc[v][k] += n[k]
    with open(path, "w") as o:
        o.write("ply\nformat ascii 1.0\nelement vertex %d\n" % len(pos))
        o.write("property float x\nproperty float y\nproperty float z\n")
        o.write("property float nx\nproperty float ny\nproperty float nz\n")
        if colors:
            o.write("property uchar red\nproperty uchar green\nproperty uchar blue\n")
        o.write("element face %d\nproperty list uchar int vertex_indices\nend_header\n" % len(faces))
        for p, n in zip(pos, acc):
            l = math.sqrt(sum(x * x for x in n)) or 1.0
            n = [x / l for x in n] if l else [0.0, 0.0, 1.0]
            o.write("%r %r %r %.7f %.7f %.7f" % (p[0], p[1], p[2], n[0], n[1], n[2]))
            o.write(" %d %d %d\n" % tuple(int(round((x * 0.5 + 0.5) * 255)) for x in n) if colors else "\n")
        for a, b, c in faces:
            o.write("3 %d %d %d\n" % (a, b, c))


def geomean(xs):
    return math.exp(sum(math.log(x) for x in xs) / len(xs)) if xs else float("nan")


def main():
    if len(sys.argv) < 3:
        print(__doc__)
        sys.exit(2)
    strata, corpus = sys.argv[1], sys.argv[2]
    md = sys.argv[sys.argv.index("--md") + 1] if "--md" in sys.argv else None
    meshes = sorted(f for f in os.listdir(corpus) if f.endswith(".off"))
    intra = ["auto", "0", "1", "2", "3"]
    attr = ["auto", "0", "1", "2", "3", "4"]
    rows_p, rows_a = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for name in meshes:
            src = os.path.join(corpus, name)
            dst = os.path.join(tmp, "out.strata")
            rows_p.append((name[:-4], [encode(strata, src, dst, ["--intra-predictor", p])[0] for p in intra]))
            pos, faces = read_off(src)
            ply = os.path.join(tmp, "attr.ply")
            write_ply_with_attributes(pos, faces, ply)
            rows_a.append((name[:-4], len(pos),
                           [encode(strata, ply, dst, ["--attribute-predictor", p])[1] for p in attr]))
            print(name, rows_p[-1][1], rows_a[-1][2], file=sys.stderr)
    lines = ["# Predictor table", "",
             "Measured by `tests/bench/predictors.py` (`strata encode`, 12-bit positions, default options "
             "otherwise). `auto` is the default: the encoder codes each level with every predictor and "
             "keeps the cheapest (per level and channel for attributes). Ratios: bytes / `auto` bytes "
             "(> 1: the fixed predictor costs more).", "",
             "## Intra-layer positions (`--intra-predictor`)", "",
             "0: mean of the 4-point rule, the parallelograms and the neighbours; 1: the parallelograms; "
             "2: mean of the parallelograms and the 4-point rule; 3: mean of the parallelograms and the "
             "neighbours. Whole-stream bytes.", "",
             "| mesh | auto | 0 | 1 | 2 | 3 |", "|---|--:|--:|--:|--:|--:|"]
    for name, b in rows_p:
        lines.append("| %s | %d | %s |" % (name, b[0], " | ".join("%d (%.3f)" % (x, x / b[0]) for x in b[1:])))
    lines.append("| geometric mean of the ratios | 1 | %s |" % " | ".join(
        "%.4f" % geomean([b[i] / b[0] for _, b in rows_p]) for i in range(1, len(intra))))
    lines += ["", "## Attributes (`--attribute-predictor`)", "",
              "Normals (10-bit octahedral) computed from each mesh, colors (8 bits) from the normals. "
              "0: neighbour mean; 1: parallelograms; 2: the star's geometric normal (normals; colors "
              "then use 0); 3: the same, reversed; 4: the neighbours weighted by 1 / squared distance. Attribute bytes, and bits per vertex for `auto`.", "",
              "| mesh | vertices | auto | auto bits/vertex | 0 | 1 | 2 | 3 | 4 |", "|---|--:|--:|--:|--:|--:|--:|--:|--:|"]
    for name, nv, b in rows_a:
        lines.append("| %s | %d | %d | %.2f | %s |" % (name, nv, b[0], 8.0 * b[0] / nv,
                                                        " | ".join("%d (%.3f)" % (x, x / b[0]) for x in b[1:])))
    lines.append("| geometric mean of the ratios | | 1 | | %s |" % " | ".join(
        "%.4f" % geomean([b[i] / b[0] for _, _, b in rows_a]) for i in range(1, len(attr))))
    text = "\n".join(lines) + "\n"
    if md:
        with open(md, "w") as f:
            f.write(text)
    print(text)


if __name__ == "__main__":
    main()
