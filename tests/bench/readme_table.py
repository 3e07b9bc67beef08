#!/usr/bin/env python3
"""Prints the README's benchmark tables from tests/bench/results.csv, rd.csv and rd.md (written by
tests/bench/run.sh), so every number in the README comes from one benchmark run."""
import csv
import math
import os
import statistics
import sys

here = os.path.dirname(os.path.abspath(__file__))
rows = list(csv.DictReader(open(os.path.join(here, "results.csv"))))
rd = list(csv.DictReader(open(os.path.join(here, "rd.csv"))))
rd_mesh = sys.argv[1] if len(sys.argv) > 1 else "bunny00"


def f(x, d=2):
    return f"{float(x):.{d}f}"


def geomean(xs):
    return math.exp(sum(math.log(x) for x in xs) / len(xs))


def pct(r, col):
    return 100.0 * float(r[col]) / float(r["triangles"])


print("| mesh | triangles | single-rate conn b/t | single-rate total b/t | progressive total b/t | levels | "
      "first level: triangles, bytes | input topology from (% of triangles) | `--preserve-topology` total b/t | its base % | "
      "Draco (speed 0) b/t | single / Draco | progressive / Draco | `--preserve-topology` / Draco | "
      "Draco vertices in → out |")
print("|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|")
for r in rows:
    print(f"| {r['mesh']} | {int(r['triangles']):,} | {f(r['single_connectivity_bpt'])} | {f(r['single_total_bpt'])} | "
          f"{f(r['prog_total_bpt'])} | {r['prog_levels']} | {r['prog_base_triangles']}, {r['prog_first_level_bytes']} | "
          f"{pct(r, 'prog_topology_level_triangles'):.1f} | {f(r['tp_total_bpt'])} | {f(r['tp_base_share_pct'], 1)} | "
          f"{f(r['draco_s0_bpt'])} | {f(r['draco_s0_single_size_ratio'])} | {f(r['draco_s0_prog_size_ratio'])} | "
          f"{f(r['draco_s0_tp_size_ratio'])} | {r['single_vertices']} → {r['draco_s0_vertices_out']} |")
manifold = [r for r in rows if r["manifold_set"] == "1"]
organic = [r for r in rows if r["organic_set"] == "1"]
print()
print(f"- single-rate connectivity, median over the {len(manifold)} manifold meshes: "
      f"**{statistics.median(float(r['single_connectivity_bpt']) for r in manifold):.2f}** bits/triangle")
print(f"- single-rate total / Draco speed 0, geometric mean: "
      f"**{geomean([float(r['draco_s0_single_size_ratio']) for r in rows]):.3f}**; progressive / Draco: "
      f"**{geomean([float(r['draco_s0_prog_size_ratio']) for r in rows]):.3f}**; `--preserve-topology` / Draco: "
      f"**{geomean([float(r['draco_s0_tp_size_ratio']) for r in rows]):.3f}**")
print(f"- the coarsest level with the input's topology, on the closed organic meshes: " +
      ", ".join(f"{r['mesh']} {pct(r, 'prog_topology_level_triangles'):.1f}%" for r in organic) +
      "; with `--preserve-topology` (the layering rounds alone): " +
      ", ".join(f"{r['mesh']} {float(r['tp_base_share_pct']):.1f}%" for r in organic))
print(f"- bytes before the first level, largest: {max(int(r['prog_first_level_bytes']) for r in rows)}; "
      f"contraction connectivity / the paper's estimate, largest: "
      f"{max(float(r['prog_contraction_paper_ratio']) for r in rows if r['prog_contraction_paper_ratio'] not in ('', 'nan', '-')):.2f}; "
      f"bits per contraction, median: connectivity "
      f"{statistics.median(float(r['prog_contraction_conn_bits']) for r in rows if r['prog_contraction_conn_bits'] not in ('', 'nan', '-')):.1f}, "
      f"geometry "
      f"{statistics.median(float(r['prog_contraction_geom_bits']) for r in rows if r['prog_contraction_geom_bits'] not in ('', 'nan', '-')):.1f}")
print(f"- intra-layer details, bits per removed vertex (connectivity): " +
      ", ".join(f"{r['mesh']} {float(r['prog_intra_bits_per_removed_vertex']):.2f}" for r in organic))
inter = [float(r["prog_inter_bits_per_paper_bound"]) for r in rows if r["prog_inter_bits_per_paper_bound"] not in ("", "nan", "-")]
print(f"- inter-layer details / the paper's n0 + n1 + n2, median over the {len(inter)} meshes that have them: "
      f"{statistics.median(inter):.2f} (range {min(inter):.2f}–{max(inter):.2f})")
print(f"- decode time Draco speed 0 / Strata, median: single-rate "
      f"{statistics.median(float(r['draco_s0_single_decode_time_ratio']) for r in rows):.2f}, progressive (all levels) "
      f"{statistics.median(float(r['draco_s0_prog_decode_time_ratio']) for r in rows):.2f}" +
      "".join(f"; speed {sp}: "
              f"{statistics.median(float(r[f'draco_s{sp}_single_decode_time_ratio']) for r in rows):.2f}, "
              f"{statistics.median(float(r[f'draco_s{sp}_prog_decode_time_ratio']) for r in rows):.2f}"
              for sp in (7, 10) if f"draco_s{sp}_single_decode_time_ratio" in rows[0]) +
      " (issue 8 names speeds 7 and 10)")
print(f"- workspace, median bytes per triangle: single-rate "
      f"{statistics.median(float(r['single_workspace_bpt']) for r in rows):.1f}, progressive "
      f"{statistics.median(float(r['prog_workspace_bpt']) for r in rows):.1f}; Draco speed 0 peak heap "
      f"{statistics.median(float(r['draco_s0_peak_heap_bytes']) / float(r['triangles']) for r in rows):.1f}")
print()
print(f"Rate–distortion of {rd_mesh} (error: symmetric sampled surface distance / bounding-box diagonal):")
print()
print("| codec | level | triangles | bytes so far | bits per input triangle | RMS | max |")
print("|---|--:|--:|--:|--:|--:|--:|")
T = next(int(r["triangles"]) for r in rows if r["mesh"] == rd_mesh)
for r in rd:
    if r["mesh"] != rd_mesh:
        continue
    print(f"| {r['codec']} | {r['level']} | {int(r['triangles']):,} | {int(r['bytes']):,} | "
          f"{8 * int(r['bytes']) / T:.2f} | {float(r['rms']):.2e} | {float(r['max']):.2e} |")

# The medians of strata_bench_rd (Strata's levels vs meshoptimizer), as rd.md has them.
rd_md = os.path.join(here, "rd.md")
if os.path.exists(rd_md):
    text = open(rd_md).read()
    start, end = text.find("## Medians over the folder"), text.find("## Per mesh")
    if start >= 0 and end > start:
        print()
        print("From tests/bench/rd.md (strata_bench_rd):")
        print()
        print(text[start + len("## Medians over the folder"):end].strip())
