#!/usr/bin/env python3
"""Side-by-side CCD throughput: deltamush's narrow phase against Tight-Inclusion as the PyPI
package ipctk ships it, on every folder of ../shared/data/ccd-queries, same options.

Run through benches/ipctk_compare.sh (it makes the venv and builds ours).
    python benches/ipctk_compare.py --ours target/release/examples/ccd_throughput \
        [--tolerance 1e-6] [--max-iterations 1000000] [--repeat 3]
Each folder is measured with ipctk and right after with ours (the ccd_throughput example,
`--only FOLDER --tsv`), so both see the same machine load. Single-thread figures are process
CPU time on both sides (over at least 0.3 s), so waiting for a shared machine's cores does not
count; ours with all threads is wall time.
"""
import argparse
import pathlib
import subprocess
import time
from fractions import Fraction

import numpy as np
import ipctk

DATA = pathlib.Path(__file__).resolve().parent.parent / ".." / "shared" / "data" / "ccd-queries"


def read_queries(path):
    """Queries of one file as (8 points, ground truth); rationals converted exactly."""
    rows = []
    for line in path.read_text().splitlines():
        if not line or line.startswith("#"):
            continue
        f = [int(x) for x in line.split(",")]
        p = np.array([float(Fraction(f[0], f[1])), float(Fraction(f[2], f[3])),
                      float(Fraction(f[4], f[5]))])
        rows.append((p, f[6] == 1))
    assert len(rows) % 8 == 0, path
    return [([r[0] for r in rows[i:i + 8]], rows[i][1]) for i in range(0, len(rows), 8)]


def folders():
    """(folder name, kind, files) in the order the Rust example uses."""
    for group in ["handcrafted", "simulation"]:
        for scene in sorted((DATA / group).iterdir()):
            for kind in ["vertex-face", "edge-edge"]:
                d = scene / kind
                if d.is_dir():
                    yield f"{group}/{scene.name}/{kind}", kind, sorted(d.iterdir())


def measure(kind, queries, args):
    """(false negatives, false positives, queries per second, seconds) of ipctk."""
    ccd = (ipctk.tight_inclusion.point_triangle_ccd if kind == "vertex-face"
           else ipctk.tight_inclusion.edge_edge_ccd)
    def run_all():
        return [ccd(*pts, min_distance=args.min_separation, tmax=1.0,
                    tolerance=args.tolerance, max_iterations=args.max_iterations)[0]
                for pts, _ in queries]
    # Process CPU time, over at least 0.3 s (as ours single-threaded).
    start = time.process_time()
    hits = run_all()
    calls = 1
    while time.process_time() - start < 0.3:
        run_all()
        calls += 1
    seconds = (time.process_time() - start) / calls
    fn = sum(1 for (_, t), h in zip(queries, hits) if t and not h)
    fp = sum(1 for (_, t), h in zip(queries, hits) if not t and h)
    return fn, fp, len(queries) / seconds, seconds


def run_ours(name, args):
    """(queries, FN, FP, q/s one thread, q/s all threads) of ours on one folder."""
    cmd = [args.ours, "--tsv", "--only", name, "--repeat", str(args.repeat),
           "--tolerance", str(args.tolerance), "--max-iterations", str(args.max_iterations),
           "--min-separation", str(args.min_separation)]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    for line in out.splitlines():
        f = line.split("\t")
        if f[0] == name:
            return (int(f[1]), int(f[2]), int(f[3]), float(f[4]), float(f[5]))
    return None


def row(name, n, fn, fp, qps, o):
    if o is None:
        o = (n, -1, -1, float("nan"), float("nan"))
    print(f"| {name:<50} | {n:>7} | {fn:>8} | {fp:>8} | {qps:>9.0f} | {o[1]:>7} | {o[2]:>7} | "
          f"{o[3]:>11.0f} | {o[4]:>12.0f} | {o[3] / qps:>8.1f} |", flush=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ours", required=True)
    ap.add_argument("--tolerance", type=float, default=1e-6)
    ap.add_argument("--max-iterations", type=int, default=1_000_000)
    ap.add_argument("--min-separation", type=float, default=0.0)
    ap.add_argument("--repeat", type=int, default=3, help="minimum runs of ours per timing")
    args = ap.parse_args()
    print(f"ipctk {getattr(ipctk, '__version__', '?')}, tolerance {args.tolerance}, "
          f"max_iterations {args.max_iterations}, min separation {args.min_separation}")
    header = (f"| {'folder':<50} | {'queries':>7} | {'ipctk FN':>8} | {'ipctk FP':>8} | "
              f"{'ipctk q/s':>9} | {'ours FN':>7} | {'ours FP':>7} | {'ours q/s 1T':>11} | "
              f"{'ours q/s all':>12} | {'ratio 1T':>8} |")
    print(header)
    print("|" + "|".join("-" * len(c) for c in header.split("|")[1:-1]) + "|")
    total = [0, 0, 0, 0.0]
    ours_total = [0, 0, 0, 0.0, 0.0]
    for name, kind, files in folders():
        queries = [q for f in files for q in read_queries(f)]
        fn, fp, qps, seconds = measure(kind, queries, args)
        total = [total[0] + len(queries), total[1] + fn, total[2] + fp, total[3] + seconds]
        o = run_ours(name, args)
        ours_total = [ours_total[0] + o[0], ours_total[1] + o[1], ours_total[2] + o[2],
                      ours_total[3] + o[0] / o[3], ours_total[4] + o[0] / o[4]]
        row(name, len(queries), fn, fp, qps, o)
    n = ours_total[0]
    row("all", total[0], total[1], total[2], total[0] / total[3],
        (n, ours_total[1], ours_total[2], n / ours_total[3], n / ours_total[4]))


if __name__ == "__main__":
    main()
